//! cybercar's control steps as `extern "C"` functions over plain `repr(C)` structs, for measuring
//! them on a Cortex-M4F (issue 9).
//!
//! Every step is one function `fn(&Input, &mut Output)` in [`steps`]; [`export_step!`] wraps one as
//! `#[no_mangle] extern "C" fn <name>_step`. Each `src/bin/<name>.rs` exports exactly one step, so
//! its ELF (thumbv7em-none-eabihf, fat LTO, `--gc-sections`, entry = the step) holds only what
//! that step reaches. The `host/` crate exports all of them from one cdylib: the same source on
//! the same inputs gives the reference outputs (`scripts/mcu_report.py` compares the two).
//!
//! A controller is built once, as a firmware does at start-up, but on the host (`<name>_init` of
//! the cdylib: the f64 validation and conversion of its configuration): its bytes are copied into
//! the target's RAM and every step ELF receives it by reference, so no construction code (f64,
//! matrix inversion) is linked into a step ELF. A linked `new` would not fold away: the
//! configuration's checks and (GB)^-1 are real f64 code. The step sets the controller's state from
//! the input: every call is independent, and host and target see exactly the same state. Equal
//! outputs on host and target also show that the controller's layout is the same on both.
//!
//! Scalars cross the boundary as their "wire" type ([`Wire`]): `f32` as itself, [`Fix`] as its raw
//! I32F32 bits (an `i64`, value = bits / 2^32), so the Fix steps convert nothing through `f64`.
#![cfg_attr(target_os = "none", no_std)]

pub mod configs;
pub mod steps;
pub mod wire;

pub use cybercar_core::Fix;
pub use wire::Wire;

/// Output flag: a divisor guard of the law was active (`guarded`).
pub const FLAG_GUARDED: u32 = 1;
/// Output flag: a command limit was active (`limited`).
pub const FLAG_LIMITED: u32 = 2;

pub use steps::{StepInfo, STEPS};

/// Exports the step `$name` of [`steps`] as
/// `#[no_mangle] extern "C" fn <name>_step(ctrl: &mut Ctrl, input: &In, output: &mut Out)`, e.g.
/// `export_step!(tracking_f32)` gives `tracking_f32_step`. The controller is opaque to C: the
/// host builds it ([`export_init!`]) and the emulator copies its bytes into the target's RAM.
#[macro_export]
macro_rules! export_step {
    ($name:ident) => {
        /// The step, exported unmangled for the emulator and ctypes.
        #[allow(unsafe_code, improper_ctypes_definitions)]
        #[export_name = concat!(stringify!($name), "_step")]
        pub extern "C" fn $name(
            ctrl: &mut $crate::steps::$name::Ctrl,
            input: &$crate::steps::$name::In,
            output: &mut $crate::steps::$name::Out,
        ) {
            $crate::steps::$name::run(ctrl, input, output)
        }
    };
}

/// Exports `<name>_init(out: &mut MaybeUninit<Ctrl>) -> u32` (host only): builds the step's
/// controller into `out` (`ctrl_size` bytes, `ctrl_align`-aligned); 0 on success, 1 if its
/// configuration was rejected (then `out` is untouched).
#[macro_export]
macro_rules! export_init {
    ($name:ident) => {
        const _: () = {
            /// The controller's construction, exported unmangled for ctypes.
            #[allow(unsafe_code, improper_ctypes_definitions)]
            #[export_name = concat!(stringify!($name), "_init")]
            pub extern "C" fn init(
                out: &mut core::mem::MaybeUninit<$crate::steps::$name::Ctrl>,
            ) -> u32 {
                match $crate::steps::$name::init() {
                    Ok(c) => {
                        out.write(c);
                        0
                    }
                    Err(_) => 1,
                }
            }
        };
    };
}

/// The panic handler of the bare-metal ELFs. No step reaches it: the symbol test fails if one
/// does (a linked `rust_begin_unwind` means some panic path survived).
#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
