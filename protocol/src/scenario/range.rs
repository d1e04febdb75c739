//! A field's allowed range and the error of a value outside it: what the `[world]` section and
//! its `[world.terrain]` check their values against.

/// A range a field must lie in, and why.
#[derive(Debug, Clone, Copy)]
pub struct Range {
    /// The field, as written in the file.
    pub field: &'static str,
    /// Smallest value allowed.
    pub min: f64,
    /// Whether `min` itself is allowed.
    pub min_inclusive: bool,
    /// Largest value allowed (inclusive).
    pub max: f64,
    /// Why the range is what it is.
    pub reason: &'static str,
}

impl Range {
    pub(crate) fn check(&self, value: f64) -> Result<(), WorldSectionError> {
        let above = if self.min_inclusive {
            value >= self.min
        } else {
            value > self.min
        };
        if value.is_finite() && above && value <= self.max {
            return Ok(());
        }
        let open = if self.min_inclusive { '[' } else { '(' };
        Err(WorldSectionError {
            field: self.field.to_string(),
            problem: format!(
                "{} is outside {open}{}, {}]: {}",
                crate::quote::value(value),
                self.min,
                self.max,
                self.reason
            ),
        })
    }
}

/// A `[world]` value out of range: "field 'world.friction': -1 is outside ...".
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("field '{field}': {problem}")]
pub struct WorldSectionError {
    /// The field, as written in the file (`world.servo.stall_torque`, `world.change.time`, ...).
    pub field: String,
    /// What is wrong with it.
    pub problem: String,
}
