//! The ranks of an MPI job as a distributed run's [`Ranks`] (feature `mpi`): `mpirun -np K
//! clusterfold run cfg.toml` shares the scans' rows, the sweeps' paths and the `windows` runs'
//! fractions among K processes, and rank 0 writes the files of a single-process run
//! (`clusterfold::framework::analysis::distributed`).
//!
//! Only the CLI's main thread calls MPI (`Threading::Funneled`): the runner gathers and
//! broadcasts between analyses' steps, never from its worker threads. The shares travel as
//! one point-to-point message per rank to rank 0; a verdict as a broadcast of its length and
//! then its bytes.

use anyhow::Context as _;
use clusterfold::framework::analysis::distributed::Ranks;
use mpi::environment::Universe;
use mpi::topology::SimpleCommunicator;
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
            world.process_at_rank(0).send(&message[..]);
            return Vec::new();
        }
        let mut messages = vec![message];
        for rank in 1..self.size {
            let (message, _status) = world.process_at_rank(mpi_rank(rank)).receive_vec::<u8>();
            messages.push(message);
        }
        messages
    }

    fn broadcast(&self, message: Vec<u8>) -> Vec<u8> {
        let world = SimpleCommunicator::world();
        let root = world.process_at_rank(0);
        let mut length = message.len() as u64;
        root.broadcast_into(&mut length);
        let mut buffer = if self.rank == 0 {
            message
        } else {
            vec![0; usize::try_from(length).unwrap_or(0)]
        };
        root.broadcast_into(&mut buffer[..]);
        buffer
    }
}
