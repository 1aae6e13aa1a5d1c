//! Distributed runs: one run shared among several processes (the ranks of an MPI job, on one
//! machine or many), each computing a share of the independent pieces of the analyses that
//! have them: a scan's grid rows, a sweep's paths (its copies across a parameter), a `windows`
//! run's cluster fractions. Rank 0 writes every file, the same bytes as a single process.
//!
//! The pieces travel as checkpoint text. Each analysis already writes every finished piece to
//! its checkpoint in a form it can read back, and a resumed run takes a checkpoint's pieces
//! instead of computing them, with the files of an uninterrupted run as the result
//! (`run --resume`). A distributed analysis is that resume, fed from the ranks:
//!
//! 1. every rank computes the pieces it is dealt (piece k goes to rank k mod K: neighbouring
//!    rows or paths, of similar cost, go to different ranks) and hands their checkpoint text
//!    to a [`Share`], writing no file;
//! 2. rank 0 gathers every rank's share ([`Ranks::gather`]);
//! 3. rank 0 runs the analysis as a resumed run whose checkpoint is the gathered pieces in
//!    order: it computes only what no rank finished (nothing, unless a rank was interrupted),
//!    and writes the tables, plots and record.
//!
//! Every other analysis (a simulation, a continuation) runs on rank 0 alone; after each
//! analysis rank 0 tells the others to go on or stop ([`Verdict`]) and hands them the state
//! it ended in, so that a later analysis that starts from it starts from the same state on
//! every rank. A rank whose share failed is reported by rank 0 with its rank and its piece
//! ([`AnalysisError::Rank`](super::AnalysisError::Rank)), after rank 0 has written what the
//! analysis gives without it.
//!
//! The framework knows no MPI: a [`Ranks`] moves the bytes. The CLI's `mpi` feature has one
//! over MPI; [`InProcessRanks`] runs the ranks as threads of one process (for tests, and for
//! trying a distributed run without MPI).

use std::collections::BTreeMap;
use std::fmt;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};

use super::record::RunStatus;

/// The processes of one distributed run, as the runner needs them: who this one is, and two
/// collective calls, each made by every rank in the same order.
pub trait Ranks: Send + Sync + fmt::Debug {
    /// This process's rank: 0 (the one that writes the files) to `size() - 1`.
    fn rank(&self) -> usize;

    /// How many processes share the run.
    fn size(&self) -> usize;

    /// Every rank hands `message`; rank 0 gets every rank's message in rank order (its own
    /// first), the others an empty vector.
    fn gather(&self, message: Vec<u8>) -> Vec<Vec<u8>>;

    /// Rank 0's `message` (the others pass an empty one), returned to every rank.
    fn broadcast(&self, message: Vec<u8>) -> Vec<u8>;
}

/// One rank's part of a distributed analysis: the pieces it computes (every `size`-th from
/// its rank) and the checkpoint text of those it finished. Filled from the analysis's worker
/// threads.
#[derive(Debug)]
pub struct Share {
    rank: usize,
    size: usize,
    pieces: Mutex<BTreeMap<usize, Vec<u8>>>,
    failure: Mutex<Option<PieceFailure>>,
}

/// A share that failed: at which piece (none when the analysis failed before its pieces),
/// and why.
#[derive(Debug, Clone, PartialEq)]
pub struct PieceFailure {
    /// The piece's index (0-based), when the failure belongs to one.
    pub piece: Option<usize>,
    /// The error's text.
    pub message: String,
}

impl Share {
    /// The share of rank `rank` of `size` (at least 1), empty.
    pub fn new(rank: usize, size: usize) -> Self {
        Self {
            rank,
            size: size.max(1),
            pieces: Mutex::new(BTreeMap::new()),
            failure: Mutex::new(None),
        }
    }

    /// Whether this rank computes piece `piece`: piece k belongs to rank k mod size.
    pub fn computes(&self, piece: usize) -> bool {
        piece % self.size == self.rank
    }

    /// Appends checkpoint text to piece `piece` (a sweep's path is finished point by point).
    pub fn record(&self, piece: usize, text: &[u8]) {
        let mut pieces = self.pieces.lock().unwrap_or_else(|e| e.into_inner());
        pieces.entry(piece).or_default().extend_from_slice(text);
    }

    /// Notes that piece `piece` (or the analysis, for `None`) failed; the first failure is
    /// the one kept.
    pub fn fail(&self, piece: Option<usize>, message: String) {
        let mut failure = self.failure.lock().unwrap_or_else(|e| e.into_inner());
        failure.get_or_insert(PieceFailure { piece, message });
    }

    /// The share as one message for [`Ranks::gather`].
    pub fn encode(self) -> Vec<u8> {
        let pieces = self.pieces.into_inner().unwrap_or_else(|e| e.into_inner());
        let failure = self.failure.into_inner().unwrap_or_else(|e| e.into_inner());
        let mut out = Vec::new();
        put(&mut out, pieces.len() as u64);
        for (piece, text) in &pieces {
            put(&mut out, *piece as u64);
            put_bytes(&mut out, text);
        }
        match failure {
            None => out.push(0),
            Some(failure) => {
                out.push(1);
                put(&mut out, failure.piece.map_or(u64::MAX, |p| p as u64));
                put_bytes(&mut out, failure.message.as_bytes());
            }
        }
        out
    }
}

/// What rank 0 gathered for one analysis: every piece's checkpoint text, and the first
/// failed share.
#[derive(Debug, Default)]
pub struct Gathered {
    pieces: BTreeMap<usize, Vec<u8>>,
    /// The first rank (in rank order) whose share failed, and its failure.
    pub failure: Option<(usize, PieceFailure)>,
}

impl Gathered {
    /// Decodes the ranks' messages, in rank order.
    ///
    /// # Errors
    /// The rank whose message is cut short or malformed (a transport fault, never expected).
    pub fn decode(messages: &[Vec<u8>]) -> Result<Self, usize> {
        let mut gathered = Self::default();
        for (rank, message) in messages.iter().enumerate() {
            let mut reader = Reader(message);
            let failure = (|| {
                for _ in 0..reader.number()? {
                    let piece = usize::try_from(reader.number()?).ok()?;
                    let text = reader.bytes()?.to_vec();
                    gathered.pieces.insert(piece, text);
                }
                match reader.byte()? {
                    0 => Some(None),
                    1 => {
                        let piece = reader.number()?;
                        let message = String::from_utf8_lossy(reader.bytes()?).into_owned();
                        Some(Some(PieceFailure {
                            piece: (piece != u64::MAX).then_some(piece as usize),
                            message,
                        }))
                    }
                    _ => None,
                }
            })()
            .ok_or(rank)?;
            if reader.0.is_empty() {
                if let (None, Some(failure)) = (&gathered.failure, failure) {
                    gathered.failure = Some((rank, failure));
                }
            } else {
                return Err(rank);
            }
        }
        Ok(gathered)
    }

    /// The checkpoint body of the gathered pieces: their texts in piece order, the form in
    /// which one process's checkpoint holds them.
    pub fn body(&self) -> Vec<u8> {
        self.pieces.values().flatten().copied().collect()
    }
}

/// Rank 0's word to the others before each analysis: go on (with how the previous analysis
/// ended, for the analyses that start from its state), or stop.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Run the next analysis. The previous one's status and final state (none before the
    /// first analysis).
    Go {
        /// How the previous analysis ended.
        previous: Option<(RunStatus, Option<Vec<f64>>)>,
    },
    /// Stop: rank 0 stopped (all done, interrupted, or failed).
    Stop,
}

impl Verdict {
    /// The verdict as one message for [`Ranks::broadcast`]; the state's numbers go bit for
    /// bit.
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::new();
        match self {
            Self::Stop => out.push(0),
            Self::Go { previous: None } => out.push(1),
            Self::Go {
                previous: Some((status, state)),
            } => {
                out.push(2);
                out.push(match status {
                    RunStatus::Completed => 0,
                    RunStatus::Interrupted => 1,
                    RunStatus::Failed => 2,
                });
                match state {
                    None => out.push(0),
                    Some(state) => {
                        out.push(1);
                        put(&mut out, state.len() as u64);
                        for v in state {
                            out.extend_from_slice(&v.to_le_bytes());
                        }
                    }
                }
            }
        }
        out
    }

    /// Reads a verdict back; `None` for a malformed message.
    pub fn decode(message: &[u8]) -> Option<Self> {
        let mut reader = Reader(message);
        let verdict = match reader.byte()? {
            0 => Self::Stop,
            1 => Self::Go { previous: None },
            2 => {
                let status = match reader.byte()? {
                    0 => RunStatus::Completed,
                    1 => RunStatus::Interrupted,
                    2 => RunStatus::Failed,
                    _ => return None,
                };
                let state = match reader.byte()? {
                    0 => None,
                    1 => {
                        let n = usize::try_from(reader.number()?).ok()?;
                        let mut state = Vec::with_capacity(n.min(reader.0.len() / 8));
                        for _ in 0..n {
                            state.push(f64::from_le_bytes(reader.take(8)?.try_into().ok()?));
                        }
                        Some(state)
                    }
                    _ => return None,
                };
                Self::Go {
                    previous: Some((status, state)),
                }
            }
            _ => return None,
        };
        reader.0.is_empty().then_some(verdict)
    }
}

fn put(out: &mut Vec<u8>, value: u64) {
    out.extend_from_slice(&value.to_le_bytes());
}

fn put_bytes(out: &mut Vec<u8>, bytes: &[u8]) {
    put(out, bytes.len() as u64);
    out.extend_from_slice(bytes);
}

/// Reads a message front to back; every call is `None` past its end.
struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        if self.0.len() < n {
            return None;
        }
        let (head, rest) = self.0.split_at(n);
        self.0 = rest;
        Some(head)
    }

    fn byte(&mut self) -> Option<u8> {
        self.take(1).map(|b| b[0])
    }

    fn number(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }

    fn bytes(&mut self) -> Option<&'a [u8]> {
        let n = usize::try_from(self.number()?).ok()?;
        self.take(n)
    }
}

/// A message between in-process ranks: its sender's rank and its bytes.
type Letter = (usize, Vec<u8>);

/// Ranks as threads of one process, joined by channels: a distributed run without MPI (the
/// tests' way of checking that a distributed run writes a single process's files, and a way
/// to try a distributed config on a laptop).
#[derive(Debug)]
pub struct InProcessRanks {
    rank: usize,
    size: usize,
    /// Rank 0: the others' gather messages; every other rank: rank 0's broadcasts.
    inbox: Mutex<Receiver<Letter>>,
    /// Rank 0: a sender to every other rank (index rank - 1); the others: one to rank 0.
    outboxes: Vec<Mutex<Sender<Letter>>>,
}

impl InProcessRanks {
    /// `size` ranks (at least 1), each to be moved to a thread of its own, in rank order.
    pub fn new(size: usize) -> Vec<Arc<Self>> {
        let size = size.max(1);
        let (to_root, root_inbox) = channel();
        let mut root_outboxes = Vec::new();
        let mut others = Vec::new();
        for rank in 1..size {
            let (to_rank, inbox) = channel();
            root_outboxes.push(Mutex::new(to_rank));
            others.push(Self {
                rank,
                size,
                inbox: Mutex::new(inbox),
                outboxes: vec![Mutex::new(to_root.clone())],
            });
        }
        let root = Self {
            rank: 0,
            size,
            inbox: Mutex::new(root_inbox),
            outboxes: root_outboxes,
        };
        std::iter::once(root).chain(others).map(Arc::new).collect()
    }

    fn send(&self, to: usize, message: Vec<u8>) {
        let outbox = self.outboxes[to].lock().unwrap_or_else(|e| e.into_inner());
        // A rank that has gone (its thread ended) takes nothing more: as with a process that
        // exited, the message is dropped.
        let _ = outbox.send((self.rank, message));
    }

    fn receive(&self) -> Option<Letter> {
        self.inbox
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .recv()
            .ok()
    }
}

impl Ranks for InProcessRanks {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    fn gather(&self, message: Vec<u8>) -> Vec<Vec<u8>> {
        if self.rank != 0 {
            self.send(0, message);
            return Vec::new();
        }
        let mut messages = vec![Vec::new(); self.size];
        messages[0] = message;
        for _ in 1..self.size {
            // A rank that has gone leaves its message empty, which does not decode.
            if let Some((rank, message)) = self.receive() {
                messages[rank] = message;
            }
        }
        messages
    }

    fn broadcast(&self, message: Vec<u8>) -> Vec<u8> {
        if self.rank != 0 {
            return self.receive().map(|(_, m)| m).unwrap_or_default();
        }
        for to in 0..self.size - 1 {
            self.send(to, message.clone());
        }
        message
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_are_dealt_round_robin_and_gathered_in_piece_order() {
        let shares: Vec<Share> = (0..3).map(|r| Share::new(r, 3)).collect();
        for piece in 0..8 {
            let owners: Vec<usize> = (0..3).filter(|&r| shares[r].computes(piece)).collect();
            assert_eq!(owners, vec![piece % 3]);
            // Two records of one piece (a path point by point) join in order.
            shares[piece % 3].record(piece, format!("{piece}a\n").as_bytes());
            shares[piece % 3].record(piece, format!("{piece}b\n").as_bytes());
        }
        shares[2].fail(Some(5), "Newton diverged".into());
        shares[2].fail(Some(2), "a later failure".into());
        let messages: Vec<Vec<u8>> = shares.into_iter().map(Share::encode).collect();
        let gathered = Gathered::decode(&messages).unwrap();
        let expected: String = (0..8).map(|p| format!("{p}a\n{p}b\n")).collect();
        assert_eq!(String::from_utf8(gathered.body()).unwrap(), expected);
        assert_eq!(
            gathered.failure,
            Some((
                2,
                PieceFailure {
                    piece: Some(5),
                    message: "Newton diverged".into()
                }
            ))
        );
    }

    #[test]
    fn the_first_failing_rank_is_reported_and_a_cut_message_names_its_rank() {
        let ok = Share::new(0, 3);
        ok.record(0, b"row\n");
        let before = Share::new(1, 3);
        before.fail(None, "no start state".into());
        let after = Share::new(2, 3);
        after.fail(Some(2), "later".into());
        let messages = vec![ok.encode(), before.encode(), after.encode()];
        let gathered = Gathered::decode(&messages).unwrap();
        let (rank, failure) = gathered.failure.unwrap();
        assert_eq!((rank, failure.piece), (1, None));
        assert_eq!(failure.message, "no start state");
        let mut cut = messages.clone();
        cut[2].pop();
        assert_eq!(Gathered::decode(&cut).unwrap_err(), 2);
        let mut long = messages;
        long[1].push(0);
        assert_eq!(Gathered::decode(&long).unwrap_err(), 1);
    }

    #[test]
    fn verdicts_carry_the_state_bit_for_bit() {
        let state = vec![0.1 + 0.2, -0.0, f64::MIN_POSITIVE / 3.0, 1e300];
        for verdict in [
            Verdict::Stop,
            Verdict::Go { previous: None },
            Verdict::Go {
                previous: Some((RunStatus::Interrupted, None)),
            },
            Verdict::Go {
                previous: Some((RunStatus::Completed, Some(state.clone()))),
            },
            Verdict::Go {
                previous: Some((RunStatus::Failed, Some(Vec::new()))),
            },
        ] {
            let message = verdict.encode();
            let back = Verdict::decode(&message).unwrap();
            assert_eq!(back, verdict);
            // Bits, not values: -0.0 == 0.0 would pass a sign lost on the way.
            let bits = |v: &Verdict| match v {
                Verdict::Go {
                    previous: Some((_, Some(s))),
                } => s.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                _ => Vec::new(),
            };
            assert_eq!(bits(&back), bits(&verdict));
            assert_eq!(Verdict::decode(&message[..message.len() - 1]), None);
        }
        assert_eq!(Verdict::decode(&[7]), None);
    }

    #[test]
    fn in_process_ranks_gather_in_rank_order_and_broadcast_rank_zeros_message() {
        let ranks = InProcessRanks::new(3);
        let handles: Vec<_> = ranks
            .into_iter()
            .map(|ranks| {
                std::thread::spawn(move || {
                    let r = ranks.rank();
                    let gathered = ranks.gather(vec![r as u8; r + 1]);
                    let told = ranks.broadcast(if r == 0 { b"go".to_vec() } else { Vec::new() });
                    (r, ranks.size(), gathered, told)
                })
            })
            .collect();
        for handle in handles {
            let (r, size, gathered, told) = handle.join().unwrap();
            assert_eq!(size, 3);
            assert_eq!(told, b"go");
            if r == 0 {
                assert_eq!(gathered, vec![vec![0], vec![1, 1], vec![2, 2, 2]]);
            } else {
                assert!(gathered.is_empty());
            }
        }
    }
}
