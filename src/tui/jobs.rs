//! Background work of the bench: one job per kind, on a thread of its own, so the bench
//! stays live while a large population runs.
//!
//! The jobs live with the run loop, not in the app state: the app asks for one
//! ([`Start`], from [`super::app::App::ensure_screen_work`]) and holds a [`JobView`] of it
//! (how far it is) in its results. A new job of a kind supersedes the running one, a job
//! the app no longer shows is cancelled ([`Jobs::retain`]), and a job whose handle is
//! dropped is cancelled: its [`Progress`] flag stops the core's run before the next
//! member, so twelve presses of a key never stack twelve runs. The bench polls for
//! results between frames.

use std::sync::{
    Arc,
    atomic::{AtomicBool, Ordering},
    mpsc::{self, Receiver, TryRecvError},
};

use crate::{
    family::Population,
    population::{PopulationResult, PopulationRun, Progress},
    robust::{RobustDesign, RobustSearch},
    study::Study,
};

/// A population result and what it was run for.
#[derive(Debug, Clone, PartialEq)]
pub struct PopulationDone {
    /// The sweep index `at_value` refers to.
    pub index: usize,
    /// The result.
    pub result: PopulationResult,
}

/// What the app shows of a running job: what it is, how far it is. Two views are equal
/// when they watch the same job.
#[derive(Debug, Clone)]
pub struct JobView {
    /// What it is, for the status line.
    pub label: String,
    /// Units of work in all (members).
    pub total: usize,
    /// The sweep index a population job is for.
    pub index: Option<usize>,
    progress: Arc<Progress>,
}

impl JobView {
    /// Units done so far.
    pub fn done(&self) -> usize {
        self.progress.done()
    }
}

impl PartialEq for JobView {
    fn eq(&self, o: &Self) -> bool {
        Arc::ptr_eq(&self.progress, &o.progress)
    }
}

/// The kinds of job.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A population run.
    Population,
    /// A robust design.
    Design,
    /// Final-state-control seeks.
    FinalState,
}

/// A job the app asks the run loop to start.
#[derive(Debug, Clone)]
pub enum Start {
    /// `count` members of `pop` on `study`, at sweep index `index`.
    Population {
        /// The study.
        study: Study,
        /// The population.
        pop: Box<Population>,
        /// Members.
        count: usize,
        /// Sweep index.
        index: usize,
    },
    /// The robust design of `study` over `count` members.
    Design {
        /// The study.
        study: Study,
        /// Members.
        count: usize,
    },
    /// Final-state-control seeks of `study`.
    FinalState {
        /// The study.
        study: Study,
        /// How they run and are judged.
        options: crate::feedforward::Options,
    },
}

/// One job on a thread: its progress, its total, and where its result arrives.
#[derive(Debug)]
pub struct Job<T> {
    /// What it is, for the status line.
    pub label: String,
    /// Units of work in all (members).
    pub total: usize,
    progress: Arc<Progress>,
    finished: Arc<AtomicBool>,
    result: Receiver<T>,
}

/// What a watcher sees of a job, even after the bench dropped it: its progress, and
/// whether its worker has ended.
#[derive(Debug, Clone)]
pub struct Watch {
    /// The job's progress.
    pub progress: Arc<Progress>,
    /// Set when the worker thread ends.
    pub finished: Arc<AtomicBool>,
}

impl<T: Send + 'static> Job<T> {
    /// Run `work` on a thread; it reports to the [`Progress`] it is given and returns
    /// `None` when cancelled.
    pub fn spawn(
        label: String,
        total: usize,
        work: impl FnOnce(&Progress) -> Option<T> + Send + 'static,
    ) -> Self {
        let progress = Arc::new(Progress::default());
        let finished = Arc::new(AtomicBool::new(false));
        let (tx, rx) = mpsc::channel();
        let (p, f) = (Arc::clone(&progress), Arc::clone(&finished));
        // Detached: a cancelled worker ends by itself at its next member.
        std::thread::spawn(move || {
            if let Some(v) = work(&p) {
                // The bench may have dropped its end: nothing to do then.
                let _ = tx.send(v);
            }
            f.store(true, Ordering::Release);
        });
        Self {
            label,
            total,
            progress,
            finished,
            result: rx,
        }
    }
}

impl<T> Job<T> {
    /// Units done so far.
    pub fn done(&self) -> usize {
        self.progress.done()
    }

    /// A watch on the job that outlives it (tests observe a cancelled job with it).
    /// What the app shows of it.
    pub fn view(&self, index: Option<usize>) -> JobView {
        JobView {
            label: self.label.clone(),
            total: self.total,
            index,
            progress: Arc::clone(&self.progress),
        }
    }

    pub fn watch(&self) -> Watch {
        Watch {
            progress: Arc::clone(&self.progress),
            finished: Arc::clone(&self.finished),
        }
    }

    /// The result, once it is there.
    fn try_take(&self) -> Option<Result<T, ()>> {
        match self.result.try_recv() {
            Ok(v) => Some(Ok(v)),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(Err(())),
        }
    }
}

impl<T> Drop for Job<T> {
    fn drop(&mut self) {
        self.progress.cancel();
    }
}

/// What a poll found.
#[derive(Debug)]
pub enum Finished {
    /// A population run ended.
    Population(Box<PopulationDone>),
    /// A robust design ended.
    Design(Box<RobustDesign>),
    /// Final-state-control seeks ended.
    FinalState(Box<crate::feedforward::FeedforwardResult>),
    /// A job's worker ended without a result (it panicked): which kind, and why.
    Failed(Kind, String),
}

/// The bench's jobs, one slot per kind.
#[derive(Debug, Default)]
pub struct Jobs {
    population: Option<Job<PopulationDone>>,
    /// The sweep index the running population job is for.
    population_index: usize,
    design: Option<Job<RobustDesign>>,
    final_state: Option<Job<Result<crate::feedforward::FeedforwardResult, String>>>,
}

impl Jobs {
    /// Run `count` members of `pop` on `study` in the background, at sweep index
    /// `index`; a population job already running is cancelled.
    pub fn start_population(
        &mut self,
        study: Study,
        pop: Population,
        count: usize,
        index: usize,
    ) -> JobView {
        let label = format!("population of {count} members");
        self.population_index = index;
        let job = Job::spawn(label, count, move |p| {
            PopulationRun::new(&study, &pop)
                .run_with(count, index, p)
                .map(|result| PopulationDone { index, result })
        });
        let view = job.view(Some(index));
        self.population = Some(job);
        view
    }

    /// Run the robust design of `study` over `count` members in the background; a
    /// design job already running is cancelled.
    pub fn start_design(&mut self, study: Study, count: usize) -> JobView {
        let label = format!("design over {count} members");
        let total = count * RobustSearch::new(&study).passes();
        let job = Job::spawn(label, total, move |p| {
            RobustSearch::new(&study).run_with(count, p)
        });
        let view = job.view(None);
        self.design = Some(job);
        view
    }

    /// Run the final-state-control seeks of `study` in the background (one unit of work:
    /// the run reports no progress); a job already running is superseded.
    pub fn start_final_state(
        &mut self,
        study: Study,
        options: crate::feedforward::Options,
    ) -> JobView {
        let label = "final-state control".to_string();
        let job = Job::spawn(label, 1, move |_| {
            Some(
                crate::feedforward::FeedforwardRun::new(&study, options)
                    .and_then(|r| r.run())
                    .map_err(|e| e.to_string()),
            )
        });
        let view = job.view(None);
        self.final_state = Some(job);
        view
    }

    /// Start what the app asked for, superseding a job of its kind; what to show of it.
    pub fn start(&mut self, s: Start) -> (Kind, JobView) {
        match s {
            Start::Population {
                study,
                pop,
                count,
                index,
            } => (
                Kind::Population,
                self.start_population(study, *pop, count, index),
            ),
            Start::Design { study, count } => (Kind::Design, self.start_design(study, count)),
            Start::FinalState { study, options } => {
                (Kind::FinalState, self.start_final_state(study, options))
            }
        }
    }

    /// Cancel every job the app no longer shows (`shown`: the views it holds): its
    /// preset, band or method changed under it.
    pub fn retain(&mut self, shown: &[&JobView]) {
        let wanted = |v: JobView| shown.iter().any(|s| **s == v);
        if self
            .population
            .as_ref()
            .is_some_and(|j| !wanted(j.view(None)))
        {
            self.population = None;
        }
        if self.design.as_ref().is_some_and(|j| !wanted(j.view(None))) {
            self.design = None;
        }
        if self
            .final_state
            .as_ref()
            .is_some_and(|j| !wanted(j.view(None)))
        {
            self.final_state = None;
        }
    }

    /// The running design job, if any.
    pub fn design(&self) -> Option<&Job<RobustDesign>> {
        self.design.as_ref()
    }

    /// The running population job, if any, and the sweep index it is for.
    pub fn population(&self) -> Option<(&Job<PopulationDone>, usize)> {
        self.population.as_ref().map(|j| (j, self.population_index))
    }

    /// True while any job runs.
    pub fn busy(&self) -> bool {
        self.population.is_some() || self.design.is_some() || self.final_state.is_some()
    }

    /// A finished job's result, if one is there.
    pub fn poll(&mut self) -> Option<Finished> {
        if let Some(job) = self.population.as_mut()
            && let Some(got) = job.try_take()
        {
            let label = job.label.clone();
            self.population = None;
            return Some(match got {
                Ok(done) => Finished::Population(Box::new(done)),
                Err(()) => Finished::Failed(
                    Kind::Population,
                    format!("{label} stopped without a result"),
                ),
            });
        }
        if let Some(job) = self.final_state.as_mut()
            && let Some(got) = job.try_take()
        {
            let label = job.label.clone();
            self.final_state = None;
            return Some(match got {
                Ok(Ok(done)) => Finished::FinalState(Box::new(done)),
                Ok(Err(why)) => Finished::Failed(Kind::FinalState, format!("{label}: {why}")),
                Err(()) => Finished::Failed(
                    Kind::FinalState,
                    format!("{label} stopped without a result"),
                ),
            });
        }
        let job = self.design.as_mut()?;
        let got = job.try_take()?;
        let label = job.label.clone();
        self.design = None;
        Some(match got {
            Ok(done) => Finished::Design(Box::new(done)),
            Err(()) => Finished::Failed(Kind::Design, format!("{label} stopped without a result")),
        })
    }
}
