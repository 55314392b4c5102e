//! How a slice view lays a medical volume on screen: which way each in-plane
//! voxel axis runs, the anatomical letters at the view's edges, and the
//! display convention (radiological or neurological).
//!
//! Slice views stay voxel-aligned (no resampling), so an oblique volume is
//! shown along its own axes with the nearest anatomical letters and its
//! obliquity named. Texture data (frame `none`) keeps the texture viewer's
//! layout: s to the right, t down in the XY view, r up in XZ and YZ, and no
//! letters.

use crate::session::state::Axis;
use crate::volume::Grid;
use serde::{Deserialize, Serialize};

/// Which side of the patient the screen's left shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Convention {
    /// Patient's right on screen left, as if facing the patient (radiology's habit).
    #[default]
    Radiological,
    /// Patient's right on screen right, as if looking from behind (neurology's habit).
    Neurological,
}

impl Convention {
    /// Its name in menus.
    pub fn label(self) -> &'static str {
        match self {
            Convention::Radiological => "Radiological (R on the left)",
            Convention::Neurological => "Neurological (R on the right)",
        }
    }
}

/// The screen layout of one slice view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orientation {
    /// The horizontal voxel axis grows to the screen's left.
    pub flip_u: bool,
    /// The vertical voxel axis grows up the screen.
    pub v_up: bool,
    /// Letters at the left, right, top and bottom edges (None for textures).
    pub letters: Option<[char; 4]>,
    /// Largest angle between a voxel axis and its nearest anatomical axis,
    /// when the volume is oblique (over a hundredth of a degree).
    pub oblique_degrees: Option<f64>,
}

/// The anatomical axis (0 L/R, 1 P/A, 2 I/S) a letter belongs to.
fn anatomical_axis(c: char) -> usize {
    match c {
        'L' | 'R' => 0,
        'P' | 'A' => 1,
        _ => 2,
    }
}

/// The letter the screen's right (for the horizontal axis) or top (for
/// the vertical) should show for an anatomical axis.
fn wanted(axis: usize, horizontal: bool, conv: Convention) -> char {
    match (axis, horizontal) {
        (0, true) if conv == Convention::Radiological => 'L',
        (0, true) => 'R',
        // Sagittal views face the patient's left: anterior on the left.
        (1, true) => 'P',
        (2, true) => 'S',
        (0, false) => 'R',
        (1, false) => 'A',
        _ => 'S',
    }
}

/// The layout of the view with normal `axis` for a volume placed by `g`.
pub fn of(g: &Grid, axis: Axis, conv: Convention) -> Orientation {
    let (pa, pb) = axis.plane();
    let (Some((u_pos, u_neg)), Some((v_pos, v_neg))) = (
        g.letters_of(g.directions[pa]),
        g.letters_of(g.directions[pb]),
    ) else {
        return Orientation {
            flip_u: false,
            v_up: axis != Axis::Z,
            letters: None,
            oblique_degrees: None,
        };
    };
    let flip_u = u_pos != wanted(anatomical_axis(u_pos), true, conv);
    let v_up = v_pos == wanted(anatomical_axis(v_pos), false, conv);
    let (left, right) = if flip_u {
        (u_pos, u_neg)
    } else {
        (u_neg, u_pos)
    };
    let (top, bottom) = if v_up { (v_pos, v_neg) } else { (v_neg, v_pos) };
    let ob = g.oblique_degrees();
    Orientation {
        flip_u,
        v_up,
        letters: Some([left, right, top, bottom]),
        oblique_degrees: (ob > 0.01).then_some(ob),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Frame};

    fn grid(cols: [[f64; 3]; 3], frame: Frame) -> Grid {
        Grid::from_columns(Dims::new(8, 8, 8), cols, [0.0; 3], frame)
    }

    const ID: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

    #[test]
    fn an_lps_axial_volume_is_shown_as_radiologists_read_it() {
        // DICOM axial: i toward L, j toward P, k toward S.
        let g = grid(ID, Frame::Lps);
        let o = of(&g, Axis::Z, Convention::Radiological);
        // Patient's right on screen left, anterior at the top.
        assert_eq!(o.letters, Some(['R', 'L', 'A', 'P']));
        assert!(!o.flip_u && !o.v_up);
        let n = of(&g, Axis::Z, Convention::Neurological);
        assert_eq!(n.letters, Some(['L', 'R', 'A', 'P']));
        assert!(n.flip_u);
        // Coronal: R/L across, superior up; sagittal: anterior on the left.
        assert_eq!(
            of(&g, Axis::Y, Convention::Radiological).letters,
            Some(['R', 'L', 'S', 'I'])
        );
        assert_eq!(
            of(&g, Axis::X, Convention::Radiological).letters,
            Some(['A', 'P', 'S', 'I'])
        );
        assert_eq!(o.oblique_degrees, None);
    }

    #[test]
    fn a_flipped_nifti_shows_the_same_anatomy_in_the_same_place() {
        // RAS identity and LAS (x flipped): i runs the other way, so the
        // view flips and the letters stay where anatomy says.
        let ras = of(&grid(ID, Frame::Ras), Axis::Z, Convention::Radiological);
        let las = of(
            &grid(
                [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                Frame::Ras,
            ),
            Axis::Z,
            Convention::Radiological,
        );
        assert_eq!(ras.letters, Some(['R', 'L', 'A', 'P']));
        assert_eq!(las.letters, ras.letters);
        assert_ne!(ras.flip_u, las.flip_u);
    }

    #[test]
    fn textures_keep_the_texture_layout_and_obliquity_is_named() {
        let t = of(&grid(ID, Frame::None), Axis::Z, Convention::Radiological);
        assert_eq!(t.letters, None);
        assert!(!t.flip_u && !t.v_up);
        assert!(of(&grid(ID, Frame::None), Axis::Y, Convention::Radiological).v_up);
        let a = 4.3f64.to_radians();
        let tilted = grid(
            [
                [1.0, 0.0, 0.0],
                [0.0, a.cos(), a.sin()],
                [0.0, -a.sin(), a.cos()],
            ],
            Frame::Ras,
        );
        let o = of(&tilted, Axis::Z, Convention::Radiological);
        assert!((o.oblique_degrees.unwrap() - 4.3).abs() < 1e-9);
        assert_eq!(o.letters, Some(['R', 'L', 'A', 'P']));
    }
}
