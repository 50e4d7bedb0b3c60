//! Planner benchmarks (filled by the planner issue).
fn main() {}
