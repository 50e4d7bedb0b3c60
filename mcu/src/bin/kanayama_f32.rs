//! The ELF of one step for the Cortex-M4F (see the crate docs); on the host an empty program.
#![cfg_attr(target_os = "none", no_std, no_main)]

cybercar_mcu::export_step!(kanayama_f32);

#[cfg(not(target_os = "none"))]
fn main() {}
