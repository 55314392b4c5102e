//! Loader tests on synthetic files.
