//! The module firmware: one tick in, messages and a servo setpoint out.

use crate::coupling::Coupling;
use crate::initial::random_initial_state;
use crate::integrator::Rkf45;
use crate::learner::ModuleLearner;
use crate::oscillator::{Oscillator, OscillatorState};
use crate::parent::ParentView;
use protocol::clock::{FirmwareTiming, ModuleClock, ParentState};
use protocol::fault::{self, FailedSet};
use protocol::geometry::HINGE_LIMIT;
use protocol::message::{FitnessMessage, ParameterMessage, SetpointMessage, StateMessage, Tick};
use protocol::units::{EnergyOutOfRange, TAU, check_energy};
use protocol::{ModuleIndex, Robot, Role};
use std::sync::Arc;

/// Everything a module's firmware is configured with at start; the coupling source and the
/// delivery parent then follow the master's topology.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirmwareConfig {
    /// This module's index in the robot.
    pub index: ModuleIndex,
    /// Oscillating or rigid.
    pub role: Role,
    /// Whether this module runs an oscillator (oscillating modules and the root).
    pub has_oscillator: bool,
    /// The module whose oscillator this one couples to (its nearest oscillating ancestor), if any.
    pub coupling_source: Option<ModuleIndex>,
    /// The module whose copies of the coupling source's states this one takes: its docking
    /// parent, which sends its own state or relays its parent's (the nearest live ancestor once
    /// the master has re-routed around failed ones). `None` for the root.
    pub delivery_parent: Option<ModuleIndex>,
    /// Joint angle the oscillation is centred on, rad (the module's initial angle).
    pub offset: f64,
    /// E, rad^2.
    pub energy: f64,
    /// phi to the coupling source, rad.
    pub phase: f64,
    /// Oscillator state at tick 0.
    pub initial: OscillatorState,
    /// How the parent's last state is used until the next one arrives.
    pub parent_state: ParentState,
    /// This module's own clock, which its oscillator is integrated on.
    pub clock: ModuleClock,
}

impl FirmwareConfig {
    /// The configuration of module `index` of `robot`, with its random initial state from `seed`
    /// and its policy and clock from `timing`. `None` if there is no such module.
    pub fn from_robot(
        robot: &Robot,
        index: ModuleIndex,
        seed: u64,
        timing: &FirmwareTiming,
    ) -> Option<FirmwareConfig> {
        let m = robot.modules.get(index)?;
        Some(FirmwareConfig {
            index,
            role: m.role,
            has_oscillator: m.has_oscillator(),
            coupling_source: robot.coupling_source(index),
            delivery_parent: m.parent(),
            offset: m.angle,
            energy: m.energy,
            phase: m.phase,
            initial: random_initial_state(seed, index),
            parent_state: timing.parent_state,
            clock: timing.clocks.clock(index),
        })
    }
}

/// A message delivered to a module at the start of a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inbound {
    /// The master's topology: the failed modules, to re-route around.
    Topology(FailedSet),
    /// An oscillator state from upstream, as ancestor `from` sent it: its own, or relayed.
    State {
        /// The ancestor whose link delivered it.
        from: ModuleIndex,
        /// The state.
        state: StateMessage,
    },
    /// New CPG parameters from the master.
    Parameters(ParameterMessage),
    /// The fitness of an evaluation, for the module's own learner (`learner = "distributed"`).
    Fitness(FitnessMessage),
}

/// What a module sends during one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outbound {
    /// The servo command, to the physics server.
    pub setpoint: SetpointMessage,
    /// The state to send to every child (own, or relayed), if any this tick.
    pub state: Option<StateMessage>,
}

/// Why parameters from the master were not applied.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ParameterRejected {
    #[error("parameters for module {got} delivered to module {me}")]
    WrongModule { me: ModuleIndex, got: ModuleIndex },
    #[error("parameters refused: {0}")]
    Energy(#[from] EnergyOutOfRange),
    #[error("phase {0} is not finite")]
    Phase(f64),
}

/// One module's firmware (paper Section III).
///
/// Each tick k it takes the messages delivered at k, answers with its setpoint and the state its
/// children get, then integrates its oscillator across the window [c(t_k), c(t_k+1)] of its own
/// clock c (10 ms, give or take its rate error) with the parent's last state used as its
/// [`ParentState`] policy says. A rigid module has no oscillator: it holds its joint at its offset
/// and relays its parent's states unchanged.
#[derive(Debug, Clone)]
pub struct Firmware {
    config: FirmwareConfig,
    oscillator: Option<Oscillator>,
    coupling: Coupling,
    parent: Option<ParentView>,
    integrator: Rkf45,
    /// The tick at whose start `oscillator.state` holds.
    state_tick: Tick,
    last: Option<(Tick, Outbound)>,
    rejected: u64,
    integration_failures: u64,
    /// The robot, to re-route when the topology changes (`None`: the topology is ignored).
    robot: Option<Arc<Robot>>,
    /// The module's own learner (`learner = "distributed"`): once it has set genes, it owns them
    /// and the master's parameters are not applied.
    learner: Option<ModuleLearner>,
    /// The learner changed since [`Firmware::take_learner_change`] last looked.
    learner_changed: bool,
}

impl Firmware {
    /// A firmware at tick 0 in its initial state.
    pub fn new(config: FirmwareConfig) -> Firmware {
        Firmware {
            oscillator: config
                .has_oscillator
                .then(|| Oscillator::new(config.energy, config.initial)),
            coupling: Coupling::new(config.phase),
            parent: None,
            integrator: Rkf45::default(),
            state_tick: 0,
            last: None,
            rejected: 0,
            integration_failures: 0,
            robot: None,
            learner: None,
            learner_changed: false,
            config,
        }
    }

    /// The firmware with its own learner (`learner = "distributed"`).
    pub fn with_learner(mut self, learner: Option<ModuleLearner>) -> Firmware {
        self.learner = learner;
        self
    }

    /// The firmware of a restarted module resuming `learner` from its checkpoint: it runs the
    /// genes the learner had set again.
    pub fn resuming(mut self, learner: ModuleLearner) -> Firmware {
        if let Some(genes) = learner.in_force() {
            self.set_genes(genes);
        }
        self.learner = Some(learner);
        self
    }

    /// The module's own learner, if it runs one.
    pub fn learner(&self) -> Option<&ModuleLearner> {
        self.learner.as_ref()
    }

    /// The learner, if it changed since the last call (what a module saves in its checkpoint).
    pub fn take_learner_change(&mut self) -> Option<&ModuleLearner> {
        std::mem::take(&mut self.learner_changed)
            .then_some(self.learner.as_ref())
            .flatten()
    }

    /// Runs (E rad^2, phi rad) from now on, without a reset (the learner's genes are in range).
    fn set_genes(&mut self, (energy, phase): (f64, f64)) {
        if let Some(osc) = &mut self.oscillator {
            osc.energy = energy;
        }
        self.coupling.phase = phase;
    }

    /// Hands a fitness to the learner and runs the genes it sets.
    fn hear_fitness(&mut self, f: FitnessMessage) {
        let running = (
            self.oscillator.map_or(self.config.energy, |o| o.energy),
            self.coupling.phase,
        );
        let Some(learner) = self.learner.as_mut() else {
            return;
        };
        let skipped = learner.skipped();
        if let Some(genes) = learner.hear(f, running) {
            if learner.skipped() > skipped {
                tracing::info!(
                    module = self.config.index,
                    evaluation = f.evaluation,
                    missed = learner.skipped() - skipped,
                    "missed a fitness: the learner skips its update"
                );
            }
            self.set_genes(genes);
            self.learner_changed = true;
        }
    }

    /// The firmware of module `index` of `robot` with its random initial state from `seed` and
    /// its policy and clock from `timing`, able to re-route around failed modules.
    pub fn for_robot(
        robot: &Arc<Robot>,
        index: ModuleIndex,
        seed: u64,
        timing: &FirmwareTiming,
    ) -> Option<Firmware> {
        let config = FirmwareConfig::from_robot(robot, index, seed, timing)?;
        let mut firmware = Firmware::new(config);
        firmware.robot = Some(robot.clone());
        Some(firmware)
    }

    /// Starts the firmware at tick `tick` instead of 0 (a module restarted mid-run): its
    /// oscillator begins there from its initial state.
    pub fn starting_at(mut self, tick: Tick) -> Firmware {
        self.state_tick = tick;
        self
    }

    /// Applies the topology `failed`: takes states from the nearest live ancestor and couples to
    /// the nearest live oscillating ancestor (every ancestor's states reach the module; it keeps
    /// its coupling source's as its delivery parent sent them). A new coupling source starts from
    /// no parent state.
    fn apply_topology(&mut self, failed: FailedSet) {
        let Some(robot) = self.robot.clone() else {
            return;
        };
        let me = self.config.index;
        self.config.delivery_parent = fault::delivery_parent(&robot, me, failed);
        let source = fault::coupling_source(&robot, me, failed);
        if source != self.config.coupling_source {
            tracing::info!(module = me, ?source, "re-routed: coupling to a new parent");
            self.config.coupling_source = source;
            self.parent = None;
        }
    }

    /// This module's configuration: as at start, with the coupling source and delivery parent
    /// the master's topology set.
    pub fn config(&self) -> &FirmwareConfig {
        &self.config
    }

    /// The oscillator, if this module runs one.
    pub fn oscillator(&self) -> Option<&Oscillator> {
        self.oscillator.as_ref()
    }

    /// The current coupling to the parent oscillator.
    pub fn coupling(&self) -> &Coupling {
        &self.coupling
    }

    /// Messages refused so far: bad parameters, or states from a module that is not the source.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// Windows the integrator could not cross with a finite state (the state was held instead).
    pub fn integration_failures(&self) -> u64 {
        self.integration_failures
    }

    /// Handles tick `tick`: takes the delivered messages, returns what the module sends.
    ///
    /// Ticks must increase; a tick not newer than the last one handled is answered again with the
    /// same output (a retransmission), and ticks skipped are integrated over.
    pub fn step(&mut self, tick: Tick, inbox: &[Inbound]) -> Outbound {
        if let Some((last_tick, out)) = self.last
            && tick <= last_tick
        {
            return out;
        }
        let mut relay = None;
        // The topology first, so that states are judged by the new route; then states, then
        // parameters, then the fitness (a master message carries the vector before it). The order of arrival within a tick does not matter.
        for message in inbox {
            if let Inbound::Topology(failed) = *message {
                self.apply_topology(failed);
            }
        }
        for message in inbox {
            match *message {
                Inbound::State { from, state } => {
                    if self.accept_state(from, state, tick) {
                        relay = Some(state);
                    }
                }
                Inbound::Parameters(_)
                    if self
                        .learner
                        .as_ref()
                        .is_some_and(|l| l.in_force().is_some()) => {}
                Inbound::Parameters(p) => {
                    if self.apply_parameters(p).is_err() {
                        self.rejected += 1;
                    }
                }
                Inbound::Fitness(f) => self.hear_fitness(f),
                Inbound::Topology(_) => {}
            }
        }
        self.advance_to(tick);
        let parent_age = self.parent.map_or(u32::MAX, |p| p.age(tick));
        let out = match self.oscillator {
            None => Outbound {
                setpoint: SetpointMessage {
                    target: self.config.offset,
                    rate: 0.0,
                    x: 0.0,
                    v: 0.0,
                    parent_age,
                    master_seq: 0,
                },
                state: relay,
            },
            Some(osc) => {
                let (x, v) = (osc.state.x, osc.state.y);
                let (target, rate) = if self.config.role == Role::Rigid {
                    (self.config.offset, 0.0)
                } else {
                    let target = (self.config.offset + x).clamp(-HINGE_LIMIT, HINGE_LIMIT);
                    (target, v / TAU)
                };
                Outbound {
                    setpoint: SetpointMessage {
                        target,
                        rate,
                        x,
                        v,
                        parent_age,
                        master_seq: 0,
                    },
                    state: Some(StateMessage {
                        origin: self.config.index as u32,
                        stamp: tick,
                        x,
                        v,
                    }),
                }
            }
        };
        self.advance_to(tick + 1);
        self.last = Some((tick, out));
        out
    }

    /// Keeps a parent state that ancestor `from` delivered at tick `tick` if it is the coupling
    /// source's, came from the delivery parent, is finite and is not older than the one held.
    /// Returns whether it was kept.
    fn accept_state(&mut self, from: ModuleIndex, s: StateMessage, tick: Tick) -> bool {
        // A NaN or infinite state (a broken sender) would make the coupling, and so this
        // oscillator and every descendant, NaN: it is refused and counted.
        if !(s.x.is_finite() && s.v.is_finite() && s.x.hypot(s.v).is_finite()) {
            self.rejected += 1;
            return false;
        }
        // A module hears its delivery parent only (its inbox's one state link); it keeps only
        // its coupling source's states, and only as its delivery parent sent them: behind a
        // rigid relay that is the relay's copy, so the relay adds its own delay (the paper's
        // firmware forwards the parent's state to the children).
        if self.config.coupling_source != Some(s.origin as ModuleIndex)
            || self.config.delivery_parent != Some(from)
        {
            return false;
        }
        if self.parent.is_some_and(|p| p.message.stamp > s.stamp) {
            return false;
        }
        self.parent = Some(ParentView {
            message: s,
            arrived: tick,
        });
        true
    }

    /// Applies new parameters in the running oscillator, without a reset.
    pub fn apply_parameters(&mut self, p: ParameterMessage) -> Result<(), ParameterRejected> {
        if p.module_index() != self.config.index {
            return Err(ParameterRejected::WrongModule {
                me: self.config.index,
                got: p.module_index(),
            });
        }
        check_energy(p.energy)?;
        if !p.phase.is_finite() {
            return Err(ParameterRejected::Phase(p.phase));
        }
        if let Some(osc) = &mut self.oscillator {
            osc.energy = p.energy;
        }
        self.coupling.phase = p.phase;
        Ok(())
    }

    /// Integrates the oscillator from its current tick to the start of `tick`, on its own clock
    /// (with the ideal clock the windows are exactly [k TICK, (k + 1) TICK]).
    fn advance_to(&mut self, tick: Tick) {
        let Some(osc) = &mut self.oscillator else {
            self.state_tick = tick;
            return;
        };
        let energy = osc.energy;
        let coupling = self.coupling;
        let parent = self.parent;
        let (policy, clock) = (self.config.parent_state, self.config.clock);
        while self.state_tick < tick {
            let t0 = clock.local(self.state_tick);
            let t1 = clock.local(self.state_tick + 1);
            let stats = self.integrator.integrate(
                |t, y| {
                    let p = parent.map_or(0.0, |pv| {
                        coupling.perturbation(y, &pv.state_at(policy, &clock, t))
                    });
                    Oscillator::derivative(energy, y, p)
                },
                t0,
                t1,
                &mut osc.state,
            );
            self.integration_failures += u64::from(stats.failed);
            self.state_tick += 1;
        }
    }
}
