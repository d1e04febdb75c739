//! The little 3-D arithmetic the pictures need: vectors as `[f64; 3]` and the affine map from
//! the ground's frame to the level world (`crate::ground` builds it, `crate::camera` applies it).

/// A 3-vector, m.
pub type V3 = [f64; 3];

/// `a . b`.
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a x b`.
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a - b`.
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + k b`.
pub fn add_scaled(a: V3, k: f64, b: V3) -> V3 {
    [a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]]
}

/// `a / |a|` (`a` itself if it is zero).
pub fn normalize(a: V3) -> V3 {
    let n = dot(a, a).sqrt();
    if n > 0.0 {
        [a[0] / n, a[1] / n, a[2] / n]
    } else {
        a
    }
}

/// `p -> m p + offset`: the ground's frame to the level world, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine {
    /// The rotation, rows.
    pub m: [[f64; 3]; 3],
    /// The translation, m.
    pub offset: V3,
    /// The rotation as a quaternion `[x, y, z, w]`.
    pub q: [f64; 4],
}

impl Affine {
    /// The identity (level ground).
    pub const IDENTITY: Affine = Affine {
        m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        offset: [0.0; 3],
        q: [0.0, 0.0, 0.0, 1.0],
    };

    /// A point of the ground's frame in the level world.
    pub fn apply(&self, p: V3) -> V3 {
        if *self == Affine::IDENTITY {
            return p;
        }
        let r = self.rotate(p);
        [
            r[0] + self.offset[0],
            r[1] + self.offset[1],
            r[2] + self.offset[2],
        ]
    }

    /// A direction of the ground's frame in the level world.
    pub fn rotate(&self, v: V3) -> V3 {
        if *self == Affine::IDENTITY {
            return v;
        }
        [dot(self.m[0], v), dot(self.m[1], v), dot(self.m[2], v)]
    }

    /// An orientation `[x, y, z, w]` of the ground's frame in the level world.
    pub fn orient(&self, q: [f64; 4]) -> [f64; 4] {
        if *self == Affine::IDENTITY {
            return q;
        }
        let (a, b) = (self.q, q);
        [
            a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
            a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
            a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
            a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
        ]
    }
}
