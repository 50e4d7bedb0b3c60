//! The baseline trackers in the loop: pure pursuit, Stanley, Kanayama (1990) and the
//! speed-scheduled LQR of `cybercar_core::control`, as [`CarLaw`]s.
//!
//! Each adapter owns what its law needs besides the reference and the measured pose:
//! - pure pursuit: a closest-point tracker of the rear axle (the foot point) and the path, for the
//!   goal at `foot.s + l_d(v)` ([`PurePursuit::look_ahead`]);
//! - Stanley: the rear axle's foot point (default `rear_axle_path = true`), or the front axle's
//!   closest point for the classic law;
//! - LQR: the rear axle's foot point;
//! - Kanayama: nothing (reference, pose and speed).
//!
//! The trackers start with a whole-path search ([`ClosestPointTracker::relocate`]) from the
//! car's initial pose and search locally afterwards. All four keep the trajectory's timing, so the
//! metrics measure them as the tracking SMC is measured: Eq. 13 against the virtual car
//! ([`MetricFrame::Trajectory`](crate::laws::MetricFrame::Trajectory)).

use cybercar_core::control::{
    ConfigError, Kanayama, KanayamaConfig, KanayamaInput, KanayamaOutput, Lqr, LqrConfig, LqrInput,
    LqrOutput, PurePursuit, PurePursuitConfig, PurePursuitInput, PurePursuitOutput, Stanley,
    StanleyConfig, StanleyInput, StanleyOutput,
};
use cybercar_core::path::{ClosestPointTracker, Path};

use crate::error::SimError;
use crate::laws::{
    CarCommand, CarContext, CarLaw, CarLawInput, CarLawSpec, LoggedTerms, ReferenceUse,
};
use crate::logged_terms;

fn flag(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

logged_terms!(
    /// `/controller` fields of pure pursuit.
    pub PurePursuitTerms: PurePursuitOutput<f64>, |o| {
        look_ahead = o.look_ahead,
        goal_extension = o.goal_extension,
        chord = o.chord,
        sin_alpha = o.sin_alpha,
        curvature = o.curvature,
        along_error = o.longitudinal.along_error,
        speed_error = o.longitudinal.speed_error,
        speed_feedforward = o.longitudinal.speed_feedforward,
        speed_feedback = o.longitudinal.speed_feedback,
        guarded = flag(o.guarded),
        limited = flag(o.limited),
    }
);

logged_terms!(
    /// `/controller` fields of Stanley.
    pub StanleyTerms: StanleyOutput<f64>, |o| {
        cross_track_error = o.cross_track_error,
        heading_term = o.heading_term,
        cross_track_term = o.cross_track_term,
        yaw_damping_term = o.yaw_damping_term,
        along_error = o.longitudinal.along_error,
        speed_error = o.longitudinal.speed_error,
        speed_feedforward = o.longitudinal.speed_feedforward,
        speed_feedback = o.longitudinal.speed_feedback,
        limited = flag(o.limited),
    }
);

logged_terms!(
    /// `/controller` fields of Kanayama's law.
    pub KanayamaTerms: KanayamaOutput<f64>, |o| {
        x_error = o.x_error,
        y_error = o.y_error,
        theta_error = o.theta_error,
        speed_law = o.speed_law,
        turn_rate = o.turn_rate,
        steering_feedforward = o.steering_feedforward,
        law_weight = o.law_weight,
        limited = flag(o.limited),
    }
);

logged_terms!(
    /// `/controller` fields of the LQR.
    pub LqrTerms: LqrOutput<f64>, |o| {
        lateral_error = o.lateral_error,
        heading_error = o.heading_error,
        k_lateral = o.k_lateral,
        k_heading = o.k_heading,
        steering_feedforward = o.steering_feedforward,
        steering_feedback = o.steering_feedback,
        along_error = o.longitudinal.along_error,
        speed_error = o.longitudinal.speed_error,
        speed_feedforward = o.longitudinal.speed_feedforward,
        speed_feedback = o.longitudinal.speed_feedback,
        limited = flag(o.limited),
    }
);

/// A tracker on the plan's path, started by a whole-path search from (x, y) m.
fn tracker_at<'p>(ctx: &CarContext<'p>, x: f64, y: f64) -> ClosestPointTracker<'p, f64> {
    let mut t = ctx.plan.tracker();
    t.relocate(x, y);
    t
}

/// Pure pursuit with its rear-axle foot-point tracker.
#[derive(Debug)]
pub struct PurePursuitLaw<'p> {
    /// The law.
    pub law: PurePursuit<f64>,
    /// Closest path point of the rear axle.
    pub rear: ClosestPointTracker<'p, f64>,
    /// The path (for the goal point).
    pub path: &'p Path<f64>,
}

impl CarLaw for PurePursuitLaw<'_> {
    fn term_names(&self) -> &'static [&'static str] {
        PurePursuitTerms::NAMES
    }

    fn reference_use(&self) -> ReferenceUse {
        // It never reads the sample's steering angle.
        ReferenceUse::NoSteering
    }

    #[inline]
    fn step(&mut self, i: &CarLawInput) -> CarCommand {
        let foot = self.rear.update(i.pose.x, i.pose.y);
        let goal = self.path.point_at(foot.s + self.law.look_ahead(i.speed));
        let o = self.law.step(&PurePursuitInput {
            reference: i.reference,
            foot,
            goal,
            pose: i.pose,
            speed: i.speed,
        });
        CarCommand {
            steering: o.steering,
            speed: o.longitudinal.speed,
            terms: PurePursuitTerms::values(&o),
        }
    }
}

impl CarLawSpec for PurePursuitConfig {
    fn wheelbase(&self) -> f64 {
        self.wheelbase
    }
    fn validate(&self) -> Result<(), ConfigError> {
        PurePursuitConfig::validate(self)
    }
    fn build<'p>(&self, ctx: &CarContext<'p>) -> Result<Box<dyn CarLaw + 'p>, SimError> {
        Ok(Box::new(PurePursuitLaw {
            law: PurePursuit::new(self)?,
            rear: tracker_at(ctx, ctx.start.x, ctx.start.y),
            path: ctx.plan.trajectory().path(),
        }))
    }
}

/// Stanley with the tracker of the point it follows (rear axle by default, else front axle).
#[derive(Debug)]
pub struct StanleyLaw<'p> {
    /// The law.
    pub law: Stanley<f64>,
    /// Closest path point of the rear axle (`rear_axle_path`) or of the front axle.
    pub tracker: ClosestPointTracker<'p, f64>,
    /// Whether the tracker follows the rear axle.
    pub rear_axle_path: bool,
}

impl CarLaw for StanleyLaw<'_> {
    fn term_names(&self) -> &'static [&'static str] {
        StanleyTerms::NAMES
    }

    fn reference_use(&self) -> ReferenceUse {
        // It never reads the sample's steering angle.
        ReferenceUse::NoSteering
    }

    #[inline]
    fn step(&mut self, i: &CarLawInput) -> CarCommand {
        let point = if self.rear_axle_path {
            self.tracker.update(i.pose.x, i.pose.y)
        } else {
            let f = self.law.front_axle(&i.pose);
            self.tracker.update(f.x, f.y)
        };
        let o = self.law.step(&StanleyInput {
            reference: i.reference,
            point,
            pose: i.pose,
            speed: i.speed,
            steering: i.steering,
        });
        CarCommand {
            steering: o.steering,
            speed: o.longitudinal.speed,
            terms: StanleyTerms::values(&o),
        }
    }
}

impl CarLawSpec for StanleyConfig {
    fn wheelbase(&self) -> f64 {
        self.wheelbase
    }
    fn validate(&self) -> Result<(), ConfigError> {
        StanleyConfig::validate(self)
    }
    fn build<'p>(&self, ctx: &CarContext<'p>) -> Result<Box<dyn CarLaw + 'p>, SimError> {
        let law = Stanley::new(self)?;
        let at = if self.rear_axle_path {
            ctx.start
        } else {
            law.front_axle(&ctx.start)
        };
        Ok(Box::new(StanleyLaw {
            law,
            tracker: tracker_at(ctx, at.x, at.y),
            rear_axle_path: self.rear_axle_path,
        }))
    }
}

/// Kanayama et al. 1990's tracking law (no path projection).
#[derive(Debug)]
pub struct KanayamaLaw(pub Kanayama<f64>);

impl CarLaw for KanayamaLaw {
    fn term_names(&self) -> &'static [&'static str] {
        KanayamaTerms::NAMES
    }

    fn reference_use(&self) -> ReferenceUse {
        // It never reads the sample's steering angle.
        ReferenceUse::NoSteering
    }

    #[inline]
    fn step(&mut self, i: &CarLawInput) -> CarCommand {
        let o = self.0.step(&KanayamaInput {
            reference: i.reference,
            pose: i.pose,
            speed: i.speed,
        });
        CarCommand {
            steering: o.steering,
            speed: o.speed,
            terms: KanayamaTerms::values(&o),
        }
    }
}

impl CarLawSpec for KanayamaConfig {
    fn wheelbase(&self) -> f64 {
        self.wheelbase
    }
    fn validate(&self) -> Result<(), ConfigError> {
        KanayamaConfig::validate(self)
    }
    fn build<'p>(&self, _: &CarContext<'p>) -> Result<Box<dyn CarLaw + 'p>, SimError> {
        Ok(Box::new(KanayamaLaw(Kanayama::new(self)?)))
    }
}

/// The speed-scheduled discrete LQR with its rear-axle foot-point tracker.
#[derive(Debug)]
pub struct LqrLaw<'p> {
    /// The law.
    pub law: Lqr<f64>,
    /// Closest path point of the rear axle.
    pub rear: ClosestPointTracker<'p, f64>,
}

impl CarLaw for LqrLaw<'_> {
    fn term_names(&self) -> &'static [&'static str] {
        LqrTerms::NAMES
    }

    fn reference_use(&self) -> ReferenceUse {
        // It never reads the sample's steering angle.
        ReferenceUse::NoSteering
    }

    #[inline]
    fn step(&mut self, i: &CarLawInput) -> CarCommand {
        let foot = self.rear.update(i.pose.x, i.pose.y);
        let o = self.law.step(&LqrInput {
            reference: i.reference,
            foot,
            pose: i.pose,
            speed: i.speed,
        });
        CarCommand {
            steering: o.steering,
            speed: o.longitudinal.speed,
            terms: LqrTerms::values(&o),
        }
    }
}

impl CarLawSpec for LqrConfig {
    fn wheelbase(&self) -> f64 {
        self.wheelbase
    }
    fn validate(&self) -> Result<(), ConfigError> {
        LqrConfig::validate(self)
    }
    /// Fails when the gains' design period `period` is not the scenario's `period_s`: discrete
    /// gains designed for another period would be silently wrong.
    fn build<'p>(&self, ctx: &CarContext<'p>) -> Result<Box<dyn CarLaw + 'p>, SimError> {
        if self.period != ctx.period_s {
            return Err(SimError::invalid(
                "controller.period",
                format!(
                    "the LQR's gains are designed for {} s but the scenario's period_s is {} s; set both",
                    self.period, ctx.period_s
                ),
            ));
        }
        Ok(Box::new(LqrLaw {
            law: Lqr::new(self)?,
            rear: tracker_at(ctx, ctx.start.x, ctx.start.y),
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_baseline_names_its_terms_once() {
        for names in [
            PurePursuitTerms::NAMES,
            StanleyTerms::NAMES,
            KanayamaTerms::NAMES,
            LqrTerms::NAMES,
        ] {
            let mut sorted = names.to_vec();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), names.len(), "{names:?}");
        }
        let o = LqrOutput {
            k_heading: 3.0,
            limited: true,
            ..LqrOutput::default()
        };
        let v = LqrTerms::values(&o);
        let at = |n: &str| v[LqrTerms::NAMES.iter().position(|x| *x == n).unwrap()];
        assert_eq!((at("k_heading"), at("limited")), (3.0, 1.0));
    }
}
