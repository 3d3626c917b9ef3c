//! The plume rule against closed-form geometry: a thruster that just clears and one that just
//! hits, for a footprint disc, the circle body and the rectangle body.

use oosim_plants::planar::{
    plume_check, Disabled, PlanarBody, PlanarPlant, PlanarRobot, PlumeCone, PlumeHit, Shape,
    ThrusterMount,
};

const EPS: f64 = 1e-9;

fn cone() -> PlumeCone {
    PlumeCone::default() // 15 degrees, 2 m
}

#[test]
fn disc_beside_the_cone_edge_just_clears_and_just_hits() {
    // Apex at 0, exhaust along +x. A disc of radius r about (1, yc) touches the upper edge
    // (the line y = x tan 15deg) when its distance yc cos a - sin a equals r.
    let a = 15f64.to_radians();
    let r = 0.3;
    let yc = (r + a.sin()) / a.cos();
    let c = cone();
    assert!(!c.meets_disc([0.0, 0.0], [1.0, 0.0], [1.0, yc + EPS], r));
    assert!(c.meets_disc([0.0, 0.0], [1.0, 0.0], [1.0, yc - EPS], r));
    // Beyond the tip along the axis: touching at 2 + r.
    assert!(!c.meets_disc([0.0, 0.0], [1.0, 0.0], [2.0 + r + EPS, 0.0], r));
    assert!(c.meets_disc([0.0, 0.0], [1.0, 0.0], [2.0 + r - EPS, 0.0], r));
    // Behind the apex: the nearest sector point is the apex itself.
    assert!(!c.meets_disc([0.0, 0.0], [1.0, 0.0], [-r - EPS, 0.0], r));
    assert!(c.meets_disc([0.0, 0.0], [1.0, 0.0], [-r + EPS, 0.0], r));
}

#[test]
fn rectangle_corner_against_the_cone_edge_and_arc() {
    let c = cone();
    let a = 15f64.to_radians();
    // A 2 x 2 box about the origin; apex at (-0.5, y0) under it, exhausting along +x. The
    // cone's upper edge y = y0 + (x + 0.5) tan a is a supporting line of the box at its corner
    // (1, -1) (1.5 / cos a < 2 m from the apex, so within the length) when
    // y0 = -1 - 1.5 tan a: the cone lies below that line and the box above it, so a hair
    // higher the corner is inside the cone and a hair lower nothing meets.
    let y0 = -1.0 - 1.5 * a.tan();
    assert!(c.meets_rectangle([-0.5, y0 + EPS], [1.0, 0.0], 2.0, 2.0));
    assert!(!c.meets_rectangle([-0.5, y0 - EPS], [1.0, 0.0], 2.0, 2.0));
    // Face-on along the axis: the arc's tip reaches the face x = -1 from an apex at x = -3.
    assert!(c.meets_rectangle([-3.0 + EPS, 0.0], [1.0, 0.0], 2.0, 2.0));
    assert!(!c.meets_rectangle([-3.0 - EPS, 0.0], [1.0, 0.0], 2.0, 2.0));
    // The apex inside the box always meets it; a cone pointing away from the box never.
    assert!(c.meets_rectangle([0.5, 0.5], [1.0, 0.0], 2.0, 2.0));
    assert!(!c.meets_rectangle([-1.0 - EPS, 0.0], [-1.0, 0.0], 2.0, 2.0));
}

fn robot(grasp: [f64; 2], base_offset: [f64; 2]) -> PlanarRobot {
    PlanarRobot {
        mass: 90.0,
        inertia: 10.0,
        footprint_radius: 0.4,
        grasp,
        base_offset,
        attitude: 0.0,
        reach: 3.0,
        force_limit: 200.0,
        torque_limit: None,
        wheel: None,
    }
}

#[test]
fn plant_rule_disables_the_thrusters_facing_the_body_or_a_robot() {
    // A circle body of radius 1; robot 0 left of it at (-2, 0), robot 1 right at (2, 0).
    let body = PlanarBody {
        mass: 400.0,
        inertia: 200.0,
        shape: Shape::Circle { radius: 1.0 },
    };
    let plant = PlanarPlant::new(
        body,
        vec![
            robot([-1.0, 0.0], [-1.0, 0.0]),
            robot([1.0, 0.0], [1.0, 0.0]),
        ],
    )
    .unwrap();
    let push = |p: [f64; 2], d: [f64; 2]| ThrusterMount::new(p, d, 10.0).unwrap();
    // Robot 0: +x thrust exhausts away (kept); -x thrust from (0.4, 0) exhausts towards the
    // body (disabled: the body). Robot 1: a thruster offset in y so that its plume, pointing
    // -x past the body, just clears or just hits the body's disc of radius 1.
    let a = 15f64.to_radians();
    // Apex (2 - 0.4, yc) along -x: the lower edge is y = yc - (1.6 - x) tan a; its distance
    // from the origin is (yc - 1.6 tan a) cos a, equal to 1 when yc = 1/cos a + 1.6 tan a.
    let yc = 1.0 / a.cos() + 1.6 * a.tan();
    let clear = push([-0.4, yc + EPS], [1.0, 0.0]);
    let hit = push([-0.4, yc - EPS], [1.0, 0.0]);
    let thrusters = vec![
        vec![push([-0.4, 0.0], [1.0, 0.0]), push([0.4, 0.0], [-1.0, 0.0])],
        vec![clear, hit],
    ];
    let disabled = plume_check(&plant, &thrusters, &cone());
    assert_eq!(
        disabled,
        vec![
            Disabled {
                robot: 0,
                thruster: 1,
                hits: PlumeHit::Body
            },
            Disabled {
                robot: 1,
                thruster: 1,
                hits: PlumeHit::Body
            },
        ]
    );
}

#[test]
fn plant_rule_names_the_robot_a_plume_meets() {
    // A small rectangle body and two robots above one another at x = -1.5: robot 0's
    // thruster exhausting +y meets robot 1's footprint (0.4 m radius, 1 m above).
    let body = PlanarBody {
        mass: 400.0,
        inertia: 200.0,
        shape: Shape::Rectangle {
            width: 1.0,
            height: 3.0,
        },
    };
    let plant = PlanarPlant::new(
        body,
        vec![
            robot([-0.5, -0.5], [-1.0, 0.0]),
            robot([-0.5, 0.5], [-1.0, 0.0]),
        ],
    )
    .unwrap();
    let t = ThrusterMount::new([0.0, 0.4], [0.0, -1.0], 10.0).unwrap();
    let disabled = plume_check(&plant, &[vec![t], vec![]], &cone());
    assert_eq!(
        disabled,
        vec![Disabled {
            robot: 0,
            thruster: 0,
            hits: PlumeHit::Robot(1)
        }]
    );
    assert!(PlumeCone {
        half_angle: 0.0,
        length: 2.0
    }
    .validate()
    .is_err());
    assert!(PlumeCone {
        half_angle: 1.6,
        length: 2.0
    }
    .validate()
    .is_err());
}
