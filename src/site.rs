//! The site around a rig: the pitch the platform must cover, the stands and
//! the working heights, in the rig's own (stadium) coordinates. Nothing here
//! changes the physics; plan views draw it and the coverage sections
//! measure the workspace against it.

use glam::DVec2;

/// An axis-aligned rectangle in the horizontal plane, m.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Rect {
    /// [lowest x, highest x], m.
    pub x_m: [f64; 2],
    /// [lowest y, highest y], m.
    pub y_m: [f64; 2],
}

impl Rect {
    /// The rectangle of `size` = (length along x, width along y) centred on `centre`.
    pub fn centred(centre: DVec2, size: [f64; 2]) -> Rect {
        Rect { x_m: [centre.x - size[0] / 2.0, centre.x + size[0] / 2.0], y_m: [centre.y - size[1] / 2.0, centre.y + size[1] / 2.0] }
    }

    pub fn width(&self) -> f64 {
        self.x_m[1] - self.x_m[0]
    }

    pub fn depth(&self) -> f64 {
        self.y_m[1] - self.y_m[0]
    }

    pub fn area(&self) -> f64 {
        self.width() * self.depth()
    }

    pub fn centre(&self) -> DVec2 {
        DVec2::new((self.x_m[0] + self.x_m[1]) / 2.0, (self.y_m[0] + self.y_m[1]) / 2.0)
    }

    /// Whether (x, y) lies in the closed rectangle.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (self.x_m[0]..=self.x_m[1]).contains(&x) && (self.y_m[0]..=self.y_m[1]).contains(&y)
    }

    /// The corners, counter-clockwise from (lowest x, lowest y).
    pub fn corners(&self) -> [DVec2; 4] {
        let ([x0, x1], [y0, y1]) = (self.x_m, self.y_m);
        [DVec2::new(x0, y0), DVec2::new(x1, y0), DVec2::new(x1, y1), DVec2::new(x0, y1)]
    }
}

/// The validated `[site]` section.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Site {
    pub name: Option<String>,
    /// The pitch, when given.
    pub pitch: Option<Rect>,
    /// Stand outlines (closed polygons), m.
    pub stands: Vec<Vec<DVec2>>,
    /// Heights at which `run` measures the coverage, m, when given.
    pub working_heights: Option<Vec<f64>>,
}
