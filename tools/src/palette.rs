//! The colour palette every figure uses (trace, sweep, campaign, calibration), so that a reader
//! meets the same colours for the same order of series.

use plotters::style::RGBColor;

const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The i-th colour of the palette shared by every figure (trace, sweep, campaign).
pub(crate) fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}
