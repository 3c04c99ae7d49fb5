//! Exact two-sphere resistance scalars for equal spheres (SPEC §2, `reference/two_sphere_series.md`).
//!
//! Scaling as in the reference tables: A by 6πμa, B and G by 4πμa², C and H by 8πμa³,
//! M by (20/3)πμa³. `s = r/a`.

/// The 22 dimensionless resistance scalars of a pair of equal spheres at s = r/a.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairScalars {
    pub x11a: f64,
    pub x12a: f64,
    pub y11a: f64,
    pub y12a: f64,
    pub y11b: f64,
    pub y12b: f64,
    pub x11c: f64,
    pub x12c: f64,
    pub y11c: f64,
    pub y12c: f64,
    pub x11g: f64,
    pub x12g: f64,
    pub y11g: f64,
    pub y12g: f64,
    pub y11h: f64,
    pub y12h: f64,
    pub x11m: f64,
    pub x12m: f64,
    pub y11m: f64,
    pub y12m: f64,
    pub z11m: f64,
    pub z12m: f64,
}

impl PairScalars {
    /// Names in the order of `to_array`, as in the reference csv headers.
    pub const NAMES: [&'static str; 22] = [
        "X11A", "X12A", "Y11A", "Y12A", "Y11B", "Y12B", "X11C", "X12C", "Y11C", "Y12C", "X11G",
        "X12G", "Y11G", "Y12G", "Y11H", "Y12H", "X11M", "X12M", "Y11M", "Y12M", "Z11M", "Z12M",
    ];

    pub fn to_array(&self) -> [f64; 22] {
        [
            self.x11a, self.x12a, self.y11a, self.y12a, self.y11b, self.y12b, self.x11c, self.x12c,
            self.y11c, self.y12c, self.x11g, self.x12g, self.y11g, self.y12g, self.y11h, self.y12h,
            self.x11m, self.x12m, self.y11m, self.y12m, self.z11m, self.z12m,
        ]
    }

    pub fn from_array(v: [f64; 22]) -> Self {
        Self {
            x11a: v[0],
            x12a: v[1],
            y11a: v[2],
            y12a: v[3],
            y11b: v[4],
            y12b: v[5],
            x11c: v[6],
            x12c: v[7],
            y11c: v[8],
            y12c: v[9],
            x11g: v[10],
            x12g: v[11],
            y11g: v[12],
            y12g: v[13],
            y11h: v[14],
            y12h: v[15],
            x11m: v[16],
            x12m: v[17],
            y11m: v[18],
            y12m: v[19],
            z11m: v[20],
            z12m: v[21],
        }
    }

    /// Component-wise difference `self − other` (used for R2B,exact − R2B,∞).
    pub fn sub(&self, other: &Self) -> Self {
        let (a, b) = (self.to_array(), other.to_array());
        Self::from_array(std::array::from_fn(|i| a[i] - b[i]))
    }
}
