//! What is shown, apart from the window that shows it: the saved model of a
//! view and what draws it without a window. Both [`crate::gui`] and
//! [`crate::cli`] stand on this room, so a session renders the same in the
//! window, in an exported image and in `volscope render --session`.
//!
//! - The saved model ([`file`], re-exported here): which file is open and
//!   how it is viewed ([`state`]), the orbit camera ([`camera`]), the
//!   transfer function ([`tf_model`]), the scene preview's choice
//!   ([`scene_state`]), the ruler ([`ruler`]), the repair of a state read
//!   from a file ([`state_limits`]), and the defaults a file chooses
//!   ([`data_defaults`], [`start_view`], [`orientation`]).
//! - Drawing without a window (feature `app`): the renderer's camera,
//!   settings and offscreen render of a view state ([`headless`]), the
//!   slice image a slice view shows ([`slice`]) and where it lands
//!   ([`slice_geometry`]), the layout of the four views ([`layout`]), and
//!   the exported picture ([`compose`]).
//!
//! It never imports egui: screen geometry and colours are in emath's and
//! ecolor's plain types (egui's math and colour crates, which the window
//! uses as they are). The window's runtime state (the loaded document,
//! caches, workers, toasts) stays in [`crate::gui`].

pub mod camera;
#[cfg(feature = "app")]
pub mod compose;
pub mod data_defaults;
#[cfg(feature = "app")]
pub mod default_volume;
pub mod file;
#[cfg(feature = "app")]
pub mod headless;
#[cfg(feature = "app")]
pub mod layout;
pub mod orientation;
pub mod ruler;
pub mod scene_state;
#[cfg(feature = "app")]
pub mod slice;
#[cfg(feature = "app")]
pub mod slice_geometry;
pub mod start_view;
pub mod state;
pub mod state_limits;
pub mod tf_model;

pub use file::{
    is_session_file, push_recent, resolve_file, write_atomic, RawSpec, Session, SessionError,
    EXTENSION, MAX_RECENT, STORAGE_KEY,
};
