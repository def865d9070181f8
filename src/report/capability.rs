//! The capability map a_max (the acceleration a pose sustains in every
//! direction) and the limit codes (which cables are at which limit where
//! a_max is reached), on the two planes of [`super::maps`].

use super::maps::{FieldStyle, SectionLayout};
use crate::error::Result;
use crate::physics::capability::{CablesAtLimits, LimitCode};
use crate::render::figure::Figure;
use crate::render::{BACKGROUND, Colormap};
use crate::sections::Workspace;
use crate::volume::{LimitShare, WorkspaceVolume, cable_limit_shares, limit_shares};

/// Limit codes by frequency (tab10), then "other".
const LIMIT_COLORS: [[u8; 4]; 8] = [
    [31, 119, 180, 255],
    [255, 127, 14, 255],
    [44, 160, 44, 255],
    [214, 39, 40, 255],
    [148, 103, 189, 255],
    [140, 86, 75, 255],
    [227, 119, 194, 255],
    [127, 127, 127, 255],
];

/// a_max where the platform can hover (`capability.png`).
pub(super) fn capability_figure(layout: &SectionLayout, capability: &[f32]) -> Result<Figure> {
    // Only where the platform can hover; a_max < 0 means it cannot.
    let field = |n: usize| if capability[n] >= 0.0 { capability[n] } else { f32::NAN };
    let (_, top) = layout.range(&field);
    let viridis = Colormap::viridis();
    let style = FieldStyle {
        colormap: &viridis,
        categorical: false,
        range: (0.0, top),
        bar_label: "a_max (m/s²)",
        legend: &[(BACKGROUND, "cannot hover")],
        title: "Capability a_max: the acceleration sustained in every direction",
    };
    layout.figure(&field, &style)
}

/// The limit codes of the static workspace on the two planes, most frequent
/// first: `code(n)` of node n, ranked by `shares`.
fn plane_limits(layout: &SectionLayout, volume: &WorkspaceVolume, code: &dyn Fn(usize) -> u32, shares: fn(Vec<u32>) -> Vec<LimitShare>) -> Vec<LimitShare> {
    shares(layout.planes.nodes(&layout.grid).filter(|n| Workspace::Static.contains(volume.data[*n])).map(code).collect())
}

/// The limit codes on the two planes, the most frequent in their own colours
/// and the rest as "other" (`limits.png`): [`LimitCode`]s of a four-cable
/// rig.
pub(super) fn limits_figure(layout: &SectionLayout, volume: &WorkspaceVolume, limit: &[u8]) -> Result<Figure> {
    let ranked = plane_limits(layout, volume, &|n| limit[n] as u32, |c| limit_shares(c.into_iter().map(|v| v as u8)));
    limits_figure_of(layout, volume, &|n| limit[n] as u32, &ranked, |code| {
        let c = LimitCode(code as u8);
        short_limit(&c.at_max(), &c.at_min())
    })
}

/// [`limits_figure`] for a rig of m ≠ 4 cables: its [`CablesAtLimits`]
/// codes.
pub(super) fn cables_at_limits_figure(layout: &SectionLayout, volume: &WorkspaceVolume, codes: &[u32]) -> Result<Figure> {
    let ranked = plane_limits(layout, volume, &|n| codes[n], cable_limit_shares);
    limits_figure_of(layout, volume, &|n| codes[n], &ranked, |code| {
        let c = CablesAtLimits(code);
        short_limit(&c.at_max(), &c.at_min())
    })
}

fn limits_figure_of(layout: &SectionLayout, volume: &WorkspaceVolume, code: &dyn Fn(usize) -> u32, ranked: &[LimitShare], label: impl Fn(u32) -> String) -> Result<Figure> {
    let shown = ranked.len().min(LIMIT_COLORS.len() - 1);
    let rank_of = |c: u32| ranked.iter().position(|s| s.code == c).map_or(shown, |r| r.min(shown)) as f32;
    let field = |n: usize| if Workspace::Static.contains(volume.data[n]) { rank_of(code(n)) } else { f32::NAN };
    let labels: Vec<String> = ranked[..shown].iter().map(|s| label(s.code)).collect();
    let mut legend: Vec<([u8; 4], &str)> = labels.iter().enumerate().map(|(r, l)| (LIMIT_COLORS[r], l.as_str())).collect();
    if ranked.len() > shown {
        legend.push((LIMIT_COLORS[shown], "other"));
    }
    legend.push((BACKGROUND, "cannot hover"));
    let colors = Colormap::categorical("limits", &LIMIT_COLORS);
    let style = FieldStyle {
        colormap: &colors,
        categorical: true,
        range: (0.0, 7.0),
        bar_label: "",
        legend: &legend,
        title: "Cables at a limit where a_max is reached (↑ t_max, ↓ t_min)",
    };
    layout.figure(&field, &style)
}

/// `cables 1↑ 3↓`: cables at t_max (↑) and t_min (↓), 0-based lists.
fn short_limit(at_max: &[usize], at_min: &[usize]) -> String {
    let mut parts: Vec<String> = at_max.iter().map(|i| format!("{}↑", i + 1)).collect();
    parts.extend(at_min.iter().map(|i| format!("{}↓", i + 1)));
    format!("cables {}", parts.join(" "))
}
