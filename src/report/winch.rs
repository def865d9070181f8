//! The winch sizing map (the largest minimum-2-norm tension any cable needs
//! over the load cases) on the two planes of [`super::maps`].

use super::maps::{FieldStyle, SectionLayout};
use crate::error::Result;
use crate::render::figure::Figure;
use crate::render::{BACKGROUND, Colormap};

/// The required tension where every load case is feasible (`winch.png`),
/// coloured over its range on the two planes.
pub(super) fn winch_figure(layout: &SectionLayout, winch: &[f32]) -> Result<Figure> {
    let field = |n: usize| winch[n];
    let magma = Colormap::magma();
    let style = FieldStyle {
        colormap: &magma,
        categorical: false,
        range: layout.range(&field),
        bar_label: "tension (N)",
        legend: &[(BACKGROUND, "some load case infeasible")],
        title: "Winch sizing: largest min-2-norm cable tension over the load cases",
    };
    layout.figure(&field, &style)
}
