//! (in progress: see the controllers issue)
