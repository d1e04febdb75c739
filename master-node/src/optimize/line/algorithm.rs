//! NR `mnbrak` and `brent`, transcribed, with bounds and an absolute tolerance.
//!
//! The functions evaluate through an [`Oracle`] that answers from the values told so far and stops
//! the run (with the point it needs) when it runs out of them.

use super::Interval;

/// Golden ratio: default magnification of successive bracketing intervals (NR `GOLD`).
const GOLD: f64 = 1.618034;
/// Largest magnification a parabolic extrapolation may take (NR `GLIMIT`).
const GLIMIT: f64 = 100.0;
/// Guard against division by zero in the parabolic extrapolation (NR `TINY`).
const TINY: f64 = 1.0e-20;
/// Golden section ratio 2 - GOLD (NR `CGOLD`).
const CGOLD: f64 = 0.381_966_0;
/// Relative part of `tol1`, so that a tiny absolute tolerance still terminates.
const REL_EPS: f64 = 1.0e-10;

/// Why a run stopped before finishing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Stop {
    /// The run needs the value at this point.
    Ask(f64),
    /// The run needs another value but the evaluation budget is used up.
    Exhausted,
}

/// Answers evaluations from the values told so far, in order.
pub(super) struct Oracle<'a> {
    values: &'a [f64],
    used: usize,
    max: usize,
    best: Option<(f64, f64)>,
}

impl<'a> Oracle<'a> {
    pub(super) fn new(values: &'a [f64], max: usize) -> Oracle<'a> {
        Oracle {
            values,
            used: 0,
            max,
            best: None,
        }
    }

    /// The best (x, f) seen; the earliest one on ties.
    pub(super) fn best(&self) -> Option<(f64, f64)> {
        self.best
    }

    fn note(&mut self, x: f64, f: f64) {
        if self.best.is_none_or(|(_, fb)| f < fb) {
            self.best = Some((x, f));
        }
    }

    fn eval(&mut self, x: f64) -> Result<f64, Stop> {
        let Some(&f) = self.values.get(self.used) else {
            return Err(if self.used >= self.max {
                Stop::Exhausted
            } else {
                Stop::Ask(x)
            });
        };
        self.used += 1;
        self.note(x, f);
        Ok(f)
    }
}

/// One line minimisation problem.
pub(super) struct Problem {
    pub origin: f64,
    pub origin_value: Option<f64>,
    pub bounds: Interval,
    pub step: f64,
    pub tolerance: f64,
}

/// A bracket: the minimum lies between `ends.0` and `ends.1` (either order), and `x` is the best
/// point found, with value `fx`.
struct Bracket {
    x: f64,
    fx: f64,
    ends: (f64, f64),
}

/// Brackets the minimum from the origin, then refines it with Brent's method.
pub(super) fn minimise(p: &Problem, o: &mut Oracle) -> Result<(f64, f64), Stop> {
    let clamp = |x: f64| p.bounds.clamp(x);
    let a = p.origin;
    let fa = match p.origin_value {
        Some(f) => {
            o.note(a, f);
            f
        }
        None => o.eval(a)?,
    };
    let mut b = clamp(a + p.step);
    if b == a {
        b = clamp(a - p.step);
    }
    if b == a {
        // The interval is a single point.
        return Ok((a, fa));
    }
    let fb = o.eval(b)?;
    let bracket = bracket(o, (a, fa), (b, fb), p.bounds)?;
    brent(o, bracket, p.tolerance)
}

/// NR `mnbrak`: given two points, searches downhill until `f(b) <= f(a)` and `f(b) <= f(c)`.
/// Trial points are clamped to `bounds`; if the function still decreases at the edge of the
/// bounds, the bracket is `[b, edge]` with the edge as its best point.
fn bracket(
    o: &mut Oracle,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    bounds: Interval,
) -> Result<Bracket, Stop> {
    let clamp = |x: f64| bounds.clamp(x);
    if fb > fa {
        // Switch roles so that we go downhill from a to b.
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut fa, &mut fb);
    }
    let edge = if b > a { bounds.hi } else { bounds.lo };
    if b == edge {
        return Ok(Bracket {
            x: b,
            fx: fb,
            ends: (a, b),
        });
    }
    let mut c = clamp(b + GOLD * (b - a));
    let mut fc = o.eval(c)?;
    while fb > fc {
        if c == edge {
            // Still downhill at the edge: the minimum is in [b, edge], best at the edge.
            return Ok(Bracket {
                x: c,
                fx: fc,
                ends: (b, c),
            });
        }
        // Parabolic extrapolation from a, b, c.
        let r = (b - a) * (fb - fc);
        let q = (b - c) * (fb - fa);
        let denominator = 2.0 * (q - r).abs().max(TINY).copysign(q - r);
        let mut u = b - ((b - c) * q - (b - a) * r) / denominator;
        // We won't go farther than this (nor past the edge).
        let ulim = clamp(b + GLIMIT * (c - b));
        let fu;
        if (b - u) * (u - c) > 0.0 {
            // Parabolic u between b and c.
            let f = o.eval(u)?;
            if f < fc {
                // Minimum between b and c.
                return Ok(Bracket {
                    x: u,
                    fx: f,
                    ends: (b, c),
                });
            }
            if f > fb {
                // Minimum between a and u.
                return Ok(Bracket {
                    x: b,
                    fx: fb,
                    ends: (a, u),
                });
            }
            // Parabolic fit was no use: default magnification.
            u = clamp(c + GOLD * (c - b));
            fu = o.eval(u)?;
        } else if (c - u) * (u - ulim) > 0.0 {
            // Parabolic u between c and its allowed limit.
            let f = o.eval(u)?;
            if f < fc {
                b = c;
                fb = fc;
                c = u;
                fc = f;
                u = clamp(c + GOLD * (c - b));
                fu = o.eval(u)?;
            } else {
                fu = f;
            }
        } else if (u - ulim) * (ulim - c) >= 0.0 {
            // Limit parabolic u to its maximum allowed value.
            u = ulim;
            fu = o.eval(u)?;
        } else {
            // Reject parabolic u, use default magnification.
            u = clamp(c + GOLD * (c - b));
            fu = o.eval(u)?;
        }
        // Eliminate the oldest point and continue.
        a = b;
        fa = fb;
        b = c;
        fb = fc;
        c = u;
        fc = fu;
    }
    Ok(Bracket {
        x: b,
        fx: fb,
        ends: (a, c),
    })
}

/// NR `brent`: golden section search with parabolic interpolation inside a bracket, until the
/// best point is within `tolerance` of both ends of the bracket.
fn brent(o: &mut Oracle, bracket: Bracket, tolerance: f64) -> Result<(f64, f64), Stop> {
    let (mut a, mut b) = (
        bracket.ends.0.min(bracket.ends.1),
        bracket.ends.0.max(bracket.ends.1),
    );
    let (mut x, mut fx) = (bracket.x, bracket.fx);
    let (mut w, mut fw, mut v, mut fv) = (x, fx, x, fx);
    // d: the step just taken; e: the step before last.
    let mut d: f64 = 0.0;
    let mut e: f64 = 0.0;
    loop {
        let xm = 0.5 * (a + b);
        let tol1 = 0.5 * tolerance + REL_EPS * x.abs();
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            return Ok((x, fx));
        }
        if e.abs() > tol1 {
            // Trial parabolic fit through x, v, w.
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let etemp = e;
            e = d;
            if p.abs() >= (0.5 * q * etemp).abs() || p <= q * (a - x) || p >= q * (b - x) {
                // Not acceptable: golden section step into the larger segment.
                e = if x >= xm { a - x } else { b - x };
                d = CGOLD * e;
            } else {
                // Parabolic step.
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
            }
        } else {
            e = if x >= xm { a - x } else { b - x };
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        // The one function evaluation per iteration.
        let fu = o.eval(u)?;
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            v = w;
            fv = fw;
            w = x;
            fw = fx;
            x = u;
            fx = fu;
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                v = w;
                fv = fw;
                w = u;
                fw = fu;
            } else if fu <= fv || v == x || v == w {
                v = u;
                fv = fu;
            }
        }
    }
}
