//! The one list of the built-in laws: [`for_each_law!`](crate::for_each_law).
//!
//! Each line names a law's `kind` (the `[controller]` tag of a scenario and the name `compare`
//! prints), its vehicle, the variant name the scenario's controller enum and the Python class use,
//! its core type, the configuration a scenario gives it, and what it reads besides its own state:
//!
//! | reads | the loop gives it |
//! |---|---|
//! | `reference` | the reference sample and the car's measurements ([`CarInput`](super::CarInput)) |
//! | `foot_point` | the same and the closest path point of a point of the car ([`ReadsFootPoint`](super::ReadsFootPoint)) |
//! | `goal` | the same, the rear axle's foot point and a goal ahead of it ([`ReadsGoal`](super::ReadsGoal)) |
//! | `control_point` | the closest path point of a control point ahead of the car and the planned motion ([`ReadsControlPoint`](super::ReadsControlPoint)) |
//! | `agv_reference` | the AGV's velocity and direction references and its encoder measurement |
//! | `agv_model` | the same and the drift of the controller's model (Soysal Eq. 22) |
//! | `agv_trajectory` | the planned trajectory, the measured pose and the encoder measurement |
//!
//! The AGV laws' configurations are the simulator's physical ones (it designs the core
//! configuration from the plant); their names resolve where the list is expanded.
//!
//! Consumers pass a macro of their own that takes the whole list (the scenario's controller
//! enum, the compare list, the Python classes, the microcontroller steps), so a law added here
//! reaches all of them.

/// Calls `$callback! { ... }` with every built-in law, one entry per law:
///
/// ```text
/// $(#[doc])* vehicle "kind" Variant(CoreType, ConfigType) via reads, reverses BOOL;
/// ```
///
/// `vehicle` is `car` or `agv`, `reads` one of the table in the [module docs](self), and
/// `reverses` whether the law tracks a reverse reference (see `docs/reversing.md`): the car
/// laws and the cascade do, in the travel frame of [`super::reverse`]; the polar baseline does
/// not (its surfaces and guards are Yang & Kim's for v > 0 and are tested only there), nor do
/// Soysal's `cmsmc` and `switching-smc`, which follow velocity and direction references rather
/// than a path (a negative velocity reference is theirs to track; no reverse path applies).
///
/// ```
/// macro_rules! kinds {
///     ($($(#[$d:meta])* $v:ident $kind:literal $variant:ident($law:ident, $cfg:ident) via $via:ident, reverses $r:literal;)*) => {
///         [$($kind),*]
///     };
/// }
/// let kinds = cybercar_core::for_each_law!(kinds);
/// assert_eq!(kinds[0], "tracking-smc");
/// assert!(kinds.contains(&"kanayama"));
/// ```
#[macro_export]
macro_rules! for_each_law {
    ($callback:ident) => {
        $callback! {
            /// Solea & Nunes trajectory-tracking SMC (Eqs. 19-28), car.
            car "tracking-smc" TrackingSmc(TrackingSmc, TrackingConfig) via reference, reverses true;
            /// Solea & Nunes path-following SMC (Eq. 34, or Eq. 35 with `look_ahead` > 0), car.
            car "path-following-smc" PathFollowingSmc(PathFollowingSmc, PathFollowingConfig) via control_point, reverses true;
            /// Polar-coordinate SMC baseline (Table 4 column G), car.
            car "polar-smc" PolarSmc(PolarSmc, PolarConfig) via reference, reverses false;
            /// Pure pursuit with a speed-scheduled look-ahead and the longitudinal law, car.
            car "pure-pursuit" PurePursuit(PurePursuit, PurePursuitConfig) via goal, reverses true;
            /// Stanley (front-axle cross-track error) with the longitudinal law, car.
            car "stanley" Stanley(Stanley, StanleyConfig) via foot_point, reverses true;
            /// Kanayama et al. 1990's stable tracking law, car.
            car "kanayama" Kanayama(Kanayama, KanayamaConfig) via reference, reverses true;
            /// Speed-scheduled discrete LQR on the lateral error model, with the longitudinal law, car.
            car "lqr" Lqr(Lqr, LqrConfig) via foot_point, reverses true;
            /// Soysal's continuous-mode SMC (Eq. 29), AGV.
            agv "cmsmc" Cmsmc(Cmsmc, AgvSmcConfig) via agv_reference, reverses false;
            /// The discontinuous law of Soysal Eqs. 21-22 (for the chattering comparison), AGV.
            agv "switching-smc" SwitchingSmc(SwitchingSmc, AgvSmcConfig) via agv_model, reverses false;
            /// Tracking SMC (outer, v and w) cascaded with the continuous-mode SMC (inner, torques), AGV.
            agv "cascade" Cascade(CascadeOuter, CascadeConfig) via agv_trajectory, reverses true;
        }
    };
}
