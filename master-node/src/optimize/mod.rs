//! The online optimiser's numerical core (paper Section V): pure, deterministic, serialisable.
//!
//! - [`LineSearch`]: Brent line minimisation with bracketing (NR `mnbrak` + `brent`), bounded,
//!   with an absolute tolerance, as an ask/tell state machine.
//! - [`Powell`]: NR's direction-set method over those line searches, ask/tell, with an event
//!   record and optional re-evaluation of an optimum a line did not move.
//! - [`ParameterSpace`]: the map between the optimiser's vector and every module's (E, phi), built
//!   from [`Gene`]s ([`genes_from_robot`] derives them from a robot, symmetric or not).
//! - [`FitnessEstimator`]: a gait's speed from the root's positions, period by period.
//! - [`OnlinePowell`]: all of it together, maximising speed.
//! - [`learner`]: the learners behind one ask/tell interface ([`Learner`]: Powell, CMA-ES, SPSA)
//!   and [`OnlineLearner`], the one the master runs (docs/learners.md).
//!
//! Nothing here does I/O or keeps time: the caller asks for the next candidate, measures it and
//! tells the value. Every state derives `Serialize`/`Deserialize` for checkpoints.

pub mod bounds;
pub mod fitness;
pub mod genes;
pub mod learner;
pub mod line;
pub mod online;
pub mod powell;
pub mod space;

pub use bounds::{Bound, line_interval};
pub use fitness::{Estimate, FitnessConfig, FitnessConfigError, FitnessEstimator, PushError};
pub use genes::{genes_from_robot, without_modules};
pub use learner::{
    AnyLearner, Cmaes, Learner, LearnerAsk, LearnerError, LearnerEvent, OnlineLearner, Spsa,
};
pub use line::{
    Interval, LineAsk, LineConfig, LineMinimum, LineSearch, LineSearchError, LineTellError,
};
pub use online::{Candidate, OnlineAsk, OnlinePowell, OnlinePowellError, paper_config};
pub use powell::{
    Evaluation, Goal, Powell, PowellAsk, PowellConfig, PowellError, PowellEvent, PowellTellError,
    Reevaluation, Stage,
};
pub use space::{
    ApplyError, Gene, GeneKind, MIN_ENERGY, ModuleGait, ParameterSpace, SpaceError, ToVectorError,
    wrap_phase,
};
