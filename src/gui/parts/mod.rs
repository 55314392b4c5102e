//! The parts [`super::app::VolscopeApp`] is made of, besides the saved
//! [`crate::session::state::ViewState`]: what is open, what draws it, the
//! threads that feed it, the chrome around it and the window's own life.
//!
//! Each part groups the fields that change together, so a method that needs
//! one part borrows only that part and the saved model stays apart from the
//! runtime state. None of them is saved; [`super::app::VolscopeApp::session`]
//! is built from the view state and [`Documents`].

mod chrome;
mod documents;
mod lifecycle;
mod view_parts;
mod workers;

pub use chrome::Chrome;
pub use documents::Documents;
pub use lifecycle::Lifecycle;
pub use view_parts::ViewParts;
pub use workers::Workers;
