//! Checks of `[manipulators]` and `controller.preload`: the contact model's ranges and the
//! combinations it does not define.

use super::{num, Checker};
use crate::config::{Contact, ControllerConfig, PlantConfig, Scenario};

pub(super) fn check_contacts(c: &mut Checker, s: &Scenario) {
    let m = &s.manipulators;
    let e = m.restitution;
    c.range(
        "manipulators.restitution",
        e,
        (0.0..=1.0).contains(&e),
        "in [0, 1]",
        "coefficient of restitution at the stops",
    );
    if m.contact == Contact::Push && !m.stops {
        c.conflict(
            "manipulators.contact",
            "`manipulators.contact` = \"push\" opens the contact at full extension, which is a stop: it needs `manipulators.stops` = true"
                .to_owned(),
            "\"push\"".to_owned(),
            "\"grasp\" with stops = false, or stops = true",
        );
    }
    let ControllerConfig::Backstepping(b) = &s.controller else {
        return;
    };
    let p = b.preload;
    if !p.is_finite() {
        c.finite("controller.preload", p, "internal squeeze, N");
        return;
    }
    if m.contact == Contact::Push && p < 0.0 {
        let message = format!(
            "`controller.preload` = {} N is a pull, but push contacts (`manipulators.contact` = \"push\") can only press",
            num(p)
        );
        c.conflict(
            "controller.preload",
            message,
            num(p),
            ">= 0 N with push contacts",
        );
    }
    if let (Some(limit), PlantConfig::FreeFlyers(_)) = (b.manipulator_force_limit, &s.plant) {
        // Each arm delivers efficiency x command, clamped to the limit: a squeeze that alone
        // reaches the limit leaves that arm no authority.
        let eff = b.manipulator_efficiency[0].max(b.manipulator_efficiency[1]);
        if limit.is_finite() && limit > 0.0 && eff.is_finite() && eff * p.abs() >= limit {
            let message = format!(
                "`controller.preload` = {} N is more than the arms may apply: {} x {} N reaches `controller.manipulator_force_limit` = {} N, leaving no force to control with",
                num(p),
                num(eff),
                num(p.abs()),
                num(limit)
            );
            c.conflict(
                "controller.preload",
                message,
                num(p),
                &format!(
                    "|preload| < manipulator_force_limit / efficiency = {} N",
                    num(limit / eff)
                ),
            );
        }
    }
}
