//! The Bluetooth link model: what happens to one message on one directed link.
//!
//! Each directed link (sender -> receiver) has a [`LinkSpec`] and its own random generator,
//! seeded from the run seed and the link's ends ([`link_seed`]), so a lockstep run with emulated
//! links stays a pure function of (scenario, seed). For every message [`Link::transmit`] draws its
//! [`Fate`]:
//!
//! - loss: independent loss with probability `loss`, and bursty loss from a Gilbert-Elliott chain
//!   (states good and bad; good -> bad with probability `p` and bad -> good with probability `r`
//!   per message; loss probability `loss_good` / `loss_bad` in each state). A message is lost when
//!   either process drops it;
//! - latency: `latency + X` with X exponential of mean `jitter` (ms): a fixed radio and stack delay
//!   plus a memoryless retransmission tail, the usual first model of Bluetooth ACL latency;
//! - reordering: with probability `reorder` a message is held 1 to 3 ticks longer than its
//!   latency asks, so that later messages overtake it;
//! - duplication: with probability `duplicate` a second copy arrives, with its own latency.
//!
//! Delays are counted in ticks on top of the bus's own one tick: a message sent during tick k with
//! delay d ticks is delivered at tick k + 1 + d. With every parameter zero a link is the plain bus.

mod plan;
mod spec;

pub use plan::{Endpoint, LinkPlan};
pub use spec::{GilbertElliott, LinkError, LinkSpec};

use crate::units::TICK;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What becomes of one message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fate {
    /// Never arrives.
    Lost,
    /// Arrives `delay` ticks after the bus would deliver it; `duplicate` is a second copy's delay.
    Delivered {
        /// Extra ticks.
        delay: u64,
        /// Extra ticks of a duplicate, if one arrives.
        duplicate: Option<u64>,
    },
}

/// The state of a Gilbert-Elliott chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelState {
    /// Few losses.
    Good,
    /// Burst of losses.
    Bad,
}

/// One directed link with its own random stream.
#[derive(Debug, Clone)]
pub struct Link {
    spec: LinkSpec,
    rng: ChaCha8Rng,
    state: ChannelState,
}

/// The seed of the link `from -> to` in a run with seed `run_seed` (SplitMix64 of the three).
pub fn link_seed(run_seed: u64, from: u32, to: u32) -> u64 {
    let mut z = run_seed
        ^ (u64::from(from) << 32 | u64::from(to)).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ 0x4C49_4E4B; // "LINK"
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Link {
    /// A link with `spec` and its own generator (see [`link_seed`]); starts in the good state.
    pub fn new(spec: LinkSpec, seed: u64) -> Link {
        Link {
            spec,
            rng: ChaCha8Rng::seed_from_u64(seed),
            state: ChannelState::Good,
        }
    }

    /// The link's parameters.
    pub fn spec(&self) -> &LinkSpec {
        &self.spec
    }

    /// The Gilbert-Elliott state the next message meets.
    pub fn state(&self) -> ChannelState {
        self.state
    }

    /// Draws the fate of the next message. The number of draws per message is fixed (so one
    /// parameter's value never shifts another's random stream).
    pub fn transmit(&mut self) -> Fate {
        let s = self.spec;
        let u_loss: f64 = self.rng.random();
        let u_burst: f64 = self.rng.random();
        let u_switch: f64 = self.rng.random();
        let u_delay: f64 = self.rng.random();
        let u_reorder: f64 = self.rng.random();
        let u_hold: f64 = self.rng.random();
        let u_dup: f64 = self.rng.random();
        let u_dup_delay: f64 = self.rng.random();
        let burst_lost = s.burst.is_some_and(|ge| {
            let p_loss = match self.state {
                ChannelState::Good => ge.loss_good,
                ChannelState::Bad => ge.loss_bad,
            };
            let lost = u_burst < p_loss;
            self.state = match self.state {
                ChannelState::Good if u_switch < ge.p => ChannelState::Bad,
                ChannelState::Bad if u_switch < ge.r => ChannelState::Good,
                other => other,
            };
            lost
        });
        if u_loss < s.loss || burst_lost {
            return Fate::Lost;
        }
        let mut delay = self.delay_ticks(u_delay);
        if u_reorder < s.reorder {
            delay += 1 + (u_hold * 3.0).floor().min(2.0) as u64;
        }
        let duplicate = (u_dup < s.duplicate).then(|| self.delay_ticks(u_dup_delay));
        Fate::Delivered { delay, duplicate }
    }

    /// Latency in ticks for a uniform draw `u`: floor((latency + Exp(jitter)) / 10 ms).
    fn delay_ticks(&self, u: f64) -> u64 {
        let jitter = if self.spec.jitter > 0.0 {
            -self.spec.jitter * (1.0 - u).ln()
        } else {
            0.0
        };
        let ms = self.spec.latency + jitter;
        (ms / (TICK * 1e3)).floor().clamp(0.0, 1e6) as u64
    }
}

#[cfg(test)]
mod tests;
