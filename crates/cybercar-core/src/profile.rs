//! (in progress: see the planner issue)
