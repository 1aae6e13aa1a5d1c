//! The ranks of an MPI job as a distributed run's [`Ranks`] (feature `mpi`): `mpirun -np K
//! clusterfold run cfg.toml` shares the scans' rows, the sweeps' paths and the `windows` runs'
//! fractions among K processes, and rank 0 writes the files of a single-process run
//! (`clusterfold::framework::analysis::distributed`).
//!
//! Only the CLI's main thread calls MPI (`Threading::Funneled`): the runner gathers and
//! broadcasts between analyses' steps, never from its worker threads. A share travels as one
//! point-to-point message from its rank to rank 0, a verdict as one from rank 0 to each rank
//! (not a collective broadcast, so that a waiting rank can poll instead of spinning).

use anyhow::Context as _;
use clusterfold::framework::analysis::distributed::Ranks;
use mpi::environment::Universe;
use mpi::topology::{Process, SimpleCommunicator};
use mpi::traits::*;

/// The world communicator's ranks, as the runner needs them.
#[derive(Debug)]
pub struct MpiRanks {
    rank: usize,
    size: usize,
}

/// Whether this process was started by an MPI launcher (`mpirun`, `srun`, `mpiexec`): only
/// then is MPI initialized, so that the `mpi` build run alone behaves as the plain one.
pub fn launched_by_mpi() -> bool {
    [
        "OMPI_COMM_WORLD_SIZE",
        "PMI_SIZE",
        "PMIX_RANK",
        "PMI_RANK",
        "MPI_LOCALNRANKS",
    ]
    .iter()
    .any(|name| std::env::var_os(name).is_some())
}

impl MpiRanks {
    /// Initializes MPI. The universe must live until the run has ended: dropping it
    /// finalizes MPI.
    pub fn initialize() -> anyhow::Result<(Universe, Self)> {
        let (universe, _threading) = mpi::initialize_with_threading(mpi::Threading::Funneled)
            .context("initializing MPI (it was initialized before)")?;
        let world = universe.world();
        let ranks = Self {
            rank: usize::try_from(world.rank()).context("a negative MPI rank")?,
            size: usize::try_from(world.size()).context("a negative MPI size")?,
        };
        Ok((universe, ranks))
    }
}

/// The tag of a rank's share sent to rank 0, and of rank 0's verdicts.
const SHARE_TAG: i32 = 1;
const VERDICT_TAG: i32 = 2;

/// The next message tagged `tag` from `source`, waited for by polling every few milliseconds
/// rather than in a blocking receive: MPI libraries spin in a blocking wait, and the other
/// ranks wait for a verdict as long as rank 0 runs the analyses it runs alone, where a
/// spinning rank would take a core from rank 0's threads on a shared node.
fn wait_for(source: &Process<'_>, tag: i32) -> Vec<u8> {
    while source.immediate_probe_with_tag(tag).is_none() {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    source.receive_vec_with_tag::<u8>(tag).0
}

/// A rank's index as MPI's integer (a world has far fewer than 2^31 ranks).
fn mpi_rank(rank: usize) -> i32 {
    i32::try_from(rank).unwrap_or(i32::MAX)
}

impl Ranks for MpiRanks {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    fn gather(&self, message: Vec<u8>) -> Vec<Vec<u8>> {
        let world = SimpleCommunicator::world();
        if self.rank != 0 {
            world
                .process_at_rank(0)
                .send_with_tag(&message[..], SHARE_TAG);
            return Vec::new();
        }
        let mut messages = vec![message];
        for rank in 1..self.size {
            let source = world.process_at_rank(mpi_rank(rank));
            messages.push(wait_for(&source, SHARE_TAG));
        }
        messages
    }

    fn broadcast(&self, message: Vec<u8>) -> Vec<u8> {
        let world = SimpleCommunicator::world();
        if self.rank != 0 {
            return wait_for(&world.process_at_rank(0), VERDICT_TAG);
        }
        for rank in 1..self.size {
            world
                .process_at_rank(mpi_rank(rank))
                .send_with_tag(&message[..], VERDICT_TAG);
        }
        message
    }
}
