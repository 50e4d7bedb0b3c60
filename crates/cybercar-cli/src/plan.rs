//! `cybercar plan` (in progress: see the planner issue).

/// Arguments of `cybercar plan`.
#[derive(clap::Args, Debug)]
pub struct PlanArgs {}

/// Runs `cybercar plan`.
pub fn run(_args: &PlanArgs) -> anyhow::Result<()> {
    Err(crate::InputError::from_display("plan: not built yet"))
}
