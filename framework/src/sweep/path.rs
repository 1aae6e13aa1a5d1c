//! Paths through parameter space: the parameter values a sweep visits, leg by leg.

use super::SweepError;

/// The order in which a one-parameter sweep visits its range [a, b].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Protocol {
    /// From a to b.
    Up,
    /// From b to a.
    Down,
    /// From a to b, then back to a (the hysteresis loop of the paper's Fig. 7).
    UpDown,
    /// From b to a, then back to b.
    DownUp,
}

/// One leg of a path: the points visited in order, with a label for the tables
/// (`up`, `down`, `forward`, `back`, `loop`).
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// How the leg runs.
    pub label: &'static str,
    /// The values of the path's parameters at each point.
    pub points: Vec<Vec<f64>>,
}

/// The parameters a sweep moves and the legs it runs, the state carried from each point to
/// the next and from the end of one leg to the start of the next.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPath {
    /// Indices of the moved parameters in the model's parameter vector.
    pub parameters: Vec<usize>,
    /// The legs in order.
    pub legs: Vec<Leg>,
}

/// The values from..to inclusive at the spacing nearest `step` that divides the range evenly.
fn division(from: f64, to: f64, step: f64) -> Result<Vec<f64>, SweepError> {
    if !(step.is_finite() && step > 0.0) {
        return Err(SweepError::Step { step });
    }
    if !(from.is_finite() && to.is_finite()) || from == to {
        return Err(SweepError::Range { from, to });
    }
    let intervals = ((to - from).abs() / step).round().max(1.0);
    if intervals > 1e7 {
        return Err(SweepError::TooManyPoints {
            points: intervals as u64 + 1,
        });
    }
    let intervals = intervals as usize;
    let n = intervals as f64;
    Ok((0..=intervals)
        .map(|i| {
            if i == 0 {
                return from;
            }
            if i == intervals {
                return to;
            }
            let value = (from * (n - i as f64) + to * i as f64) / n;
            // On a decimal grid (-3 + 0.02 i) the arithmetic leaves a last-bit error that
            // would show in every table (-2.7199999999999998); the value rounded to 12
            // decimals is the one meant, and moves a point by at most 5e-13.
            if (to - from).abs() >= 1e-6 {
                format!("{value:.12}").parse().unwrap_or(value)
            } else {
                value
            }
        })
        .collect())
}

impl SweepPath {
    /// The parameter `parameter` over [a, b] (`range`), in steps of about `step` (adjusted so
    /// that they divide the range; both ends are visited), in the order of `protocol`. A
    /// leg that comes back visits the turning point again, so both legs have the same points.
    pub fn line(
        parameter: usize,
        range: [f64; 2],
        step: f64,
        protocol: Protocol,
    ) -> Result<Self, SweepError> {
        let up = division(range[0], range[1], step)?;
        let down: Vec<f64> = up.iter().rev().copied().collect();
        let leg = |label, values: &Vec<f64>| Leg {
            label,
            points: values.iter().map(|&v| vec![v]).collect(),
        };
        let legs = match protocol {
            Protocol::Up => vec![leg("up", &up)],
            Protocol::Down => vec![leg("down", &down)],
            Protocol::UpDown => vec![leg("up", &up), leg("down", &down)],
            Protocol::DownUp => vec![leg("down", &down), leg("up", &up)],
        };
        Ok(Self {
            parameters: vec![parameter],
            legs,
        })
    }

    /// A polyline through `vertices` in the plane of two parameters, each segment divided at
    /// a spacing of about `step` (in the Euclidean norm of the plane). `closed` adds the
    /// segment back to the first vertex (one leg, `loop`); `and_back` runs the path again
    /// in reverse as a second leg (`forward`, then `back`).
    pub fn polyline(
        parameters: [usize; 2],
        vertices: &[[f64; 2]],
        step: f64,
        closed: bool,
        and_back: bool,
    ) -> Result<Self, SweepError> {
        if vertices.len() < 2 {
            return Err(SweepError::Vertices {
                count: vertices.len(),
            });
        }
        let mut corners = vertices.to_vec();
        if closed {
            corners.push(vertices[0]);
        }
        let mut points: Vec<Vec<f64>> = vec![corners[0].to_vec()];
        for pair in corners.windows(2) {
            let ([x0, y0], [x1, y1]) = (pair[0], pair[1]);
            let length = (x1 - x0).hypot(y1 - y0);
            // Divide the segment by its arclength; the first point is the previous end.
            for s in division(0.0, length, step)?.into_iter().skip(1) {
                let t = s / length;
                points.push(vec![x0 + (x1 - x0) * t, y0 + (y1 - y0) * t]);
            }
        }
        let label = if closed { "loop" } else { "forward" };
        let mut legs = vec![Leg {
            label,
            points: points.clone(),
        }];
        if and_back {
            points.reverse();
            legs.push(Leg {
                label: "back",
                points,
            });
        }
        Ok(Self {
            parameters: parameters.to_vec(),
            legs,
        })
    }

    /// The number of points over all legs.
    pub fn len(&self) -> usize {
        self.legs.iter().map(|l| l.points.len()).sum()
    }

    /// True when the path visits no point (never for a constructed path).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_divides_its_range_and_comes_back_through_the_same_points() {
        let path = SweepPath::line(3, [-2.0, -1.0], 0.26, Protocol::UpDown).unwrap();
        assert_eq!(path.parameters, vec![3]);
        assert_eq!(path.legs.len(), 2);
        let up: Vec<f64> = path.legs[0].points.iter().map(|p| p[0]).collect();
        // 1 / 0.26 = 3.85: four intervals of 0.25.
        assert_eq!(up, vec![-2.0, -1.75, -1.5, -1.25, -1.0]);
        // A decimal grid gives its decimals, not their last-bit neighbours.
        let fine = SweepPath::line(0, [-2.76, -2.6], 0.02, Protocol::Up).unwrap();
        let values: Vec<f64> = fine.legs[0].points.iter().map(|p| p[0]).collect();
        assert_eq!(values[2], -2.72);
        assert_eq!(values[7], -2.62);
        // Around zero too: (to - from) decides the rounding, not (to + from).
        let around_zero = SweepPath::line(0, [-0.3, 0.3], 0.1, Protocol::Up).unwrap();
        let values: Vec<f64> = around_zero.legs[0].points.iter().map(|p| p[0]).collect();
        assert_eq!(values, vec![-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3]);
        // A tiny range is divided exactly, without rounding.
        let tiny = SweepPath::line(0, [1e-9, 2e-9], 1e-10, Protocol::Up).unwrap();
        assert_eq!(tiny.legs[0].points[5][0], (1e-9 * 5.0 + 2e-9 * 5.0) / 10.0);
        assert_eq!(path.legs[0].label, "up");
        let down: Vec<f64> = path.legs[1].points.iter().map(|p| p[0]).collect();
        assert_eq!(down, vec![-1.0, -1.25, -1.5, -1.75, -2.0]);
        assert_eq!(path.legs[1].label, "down");
        assert_eq!(path.len(), 10);
        let down_up = SweepPath::line(0, [0.0, 1.0], 0.5, Protocol::DownUp).unwrap();
        assert_eq!(
            down_up.legs[0].points,
            vec![vec![1.0], vec![0.5], vec![0.0]]
        );
        assert_eq!(down_up.legs[1].label, "up");
        let down = SweepPath::line(0, [0.0, 1.0], 0.5, Protocol::Down).unwrap();
        assert_eq!(down.legs.len(), 1);
        assert_eq!(down.legs[0].points[0], vec![1.0]);
        // A step larger than the range still visits both ends.
        let one = SweepPath::line(0, [0.0, 1.0], 5.0, Protocol::Up).unwrap();
        assert_eq!(one.legs[0].points, vec![vec![0.0], vec![1.0]]);
    }

    #[test]
    fn bad_lines_are_refused_by_what_is_wrong() {
        assert!(matches!(
            SweepPath::line(0, [0.0, 1.0], 0.0, Protocol::Up),
            Err(SweepError::Step { .. })
        ));
        assert!(matches!(
            SweepPath::line(0, [0.0, 1.0], f64::NAN, Protocol::Up),
            Err(SweepError::Step { .. })
        ));
        assert!(matches!(
            SweepPath::line(0, [1.0, 1.0], 0.1, Protocol::Up),
            Err(SweepError::Range { .. })
        ));
        for range in [[0.0, f64::INFINITY], [f64::NAN, 1.0]] {
            assert!(matches!(
                SweepPath::line(0, range, 0.1, Protocol::Up),
                Err(SweepError::Range { .. })
            ));
        }
        assert!(matches!(
            SweepPath::line(0, [0.0, 1.0], 1e-9, Protocol::Up),
            Err(SweepError::TooManyPoints {
                points: 1_000_000_001
            })
        ));
    }

    #[test]
    fn a_closed_polyline_returns_to_its_first_vertex() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let path = SweepPath::polyline([1, 0], &square, 0.5, true, false).unwrap();
        assert_eq!(path.parameters, vec![1, 0]);
        assert_eq!(path.legs.len(), 1);
        let points = &path.legs[0].points;
        assert_eq!(path.legs[0].label, "loop");
        // Four sides of two steps each, and the start.
        assert_eq!(points.len(), 9);
        assert_eq!(points[0], vec![0.0, 0.0]);
        assert_eq!(points[2], vec![1.0, 0.0]);
        assert_eq!(points[3], vec![1.0, 0.5]);
        assert_eq!(points[8], vec![0.0, 0.0]);
        let open = SweepPath::polyline([0, 1], &square[..2], 0.25, false, true).unwrap();
        assert_eq!(open.legs[0].label, "forward");
        assert_eq!(open.legs[0].points.len(), 5);
        assert_eq!(open.legs[1].label, "back");
        assert_eq!(open.legs[1].points[0], vec![1.0, 0.0]);
        assert_eq!(open.legs[1].points[4], vec![0.0, 0.0]);
        assert!(matches!(
            SweepPath::polyline([0, 1], &square[..1], 0.25, false, false),
            Err(SweepError::Vertices { count: 1 })
        ));
        // A segment of length 2 is divided by its arclength: t = s / 2 along it.
        let long = SweepPath::polyline([0, 1], &[[0.0, 1.0], [2.0, 1.0]], 0.5, false, false);
        let xs: Vec<f64> = long.unwrap().legs[0].points.iter().map(|p| p[0]).collect();
        assert_eq!(xs, [0.0, 0.5, 1.0, 1.5, 2.0]);
        assert!(!path.is_empty());
        let no_legs = SweepPath {
            parameters: vec![0],
            legs: Vec::new(),
        };
        assert!(no_legs.is_empty());
        // A repeated vertex is a segment of length zero.
        assert!(matches!(
            SweepPath::polyline([0, 1], &[[0.0, 0.0], [0.0, 0.0]], 0.25, false, false),
            Err(SweepError::Range { .. })
        ));
    }
}
