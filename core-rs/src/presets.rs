//! Named winds: each is just a set of parameters (the web app turns them into links).

use crate::params::{EmitterParams, Params};

fn stream(
    u: f32,
    v: f32,
    dir: [f32; 2],
    speed: f32,
    spacing: f32,
    height: [f32; 2],
    weight: [f32; 2],
) -> EmitterParams {
    EmitterParams {
        origin: [u, v],
        direction: dir,
        speed,
        spacing,
        height,
        weight,
        jitter: 0.04,
        ridge: 1.0,
    }
}

/// The presets, by name: "Default", "Gentle breeze", "Gale", "Slow billow", "Flutter",
/// "Rolling folds".
pub fn presets() -> Vec<(&'static str, Params)> {
    let base = Params::default();
    vec![
        ("Default", base.clone()),
        (
            "Gentle breeze",
            Params {
                emitters: vec![stream(
                    0.65,
                    1.2,
                    [0.0, -1.0],
                    0.004,
                    0.42,
                    [0.02, 0.035],
                    [0.28, 0.36],
                )],
                gust_strength: 0.2,
                gust_period: 240.0,
                wander: 4.0,
                flutter: 0.05,
                ..base.clone()
            },
        ),
        (
            "Gale",
            Params {
                // Parallel streams: crossing streams make crests swallow each other in the
                // power diagram, which pops.
                emitters: vec![
                    stream(
                        0.2,
                        1.2,
                        [0.2, -1.0],
                        0.012,
                        0.26,
                        [0.04, 0.07],
                        [0.16, 0.22],
                    ),
                    stream(
                        0.65,
                        1.2,
                        [0.2, -1.0],
                        0.012,
                        0.26,
                        [0.04, 0.07],
                        [0.16, 0.22],
                    ),
                    stream(
                        1.1,
                        1.2,
                        [0.2, -1.0],
                        0.012,
                        0.26,
                        [0.03, 0.06],
                        [0.16, 0.22],
                    ),
                ],
                gust_strength: 0.35,
                gust_period: 90.0,
                wander: 4.0,
                flutter: 0.1,
                flutter_period: 30.0,
                ..base.clone()
            },
        ),
        (
            "Slow billow",
            Params {
                emitters: vec![
                    stream(0.45, 1.2, [0.0, -1.0], 0.003, 0.5, [0.05, 0.08], [0.3, 0.4]),
                    stream(
                        0.95,
                        1.25,
                        [0.0, -1.0],
                        0.003,
                        0.55,
                        [0.05, 0.08],
                        [0.3, 0.4],
                    ),
                ],
                gust_strength: 0.15,
                gust_period: 300.0,
                wander: 3.0,
                flutter: 0.05,
                grow_in: 80.0,
                decay: 60.0,
                ..base.clone()
            },
        ),
        (
            "Flutter",
            Params {
                emitters: vec![
                    stream(
                        -0.1,
                        0.75,
                        [1.0, -0.25],
                        0.008,
                        0.16,
                        [0.015, 0.03],
                        [0.1, 0.14],
                    ),
                    stream(
                        -0.1,
                        0.35,
                        [1.0, -0.25],
                        0.008,
                        0.16,
                        [0.015, 0.03],
                        [0.1, 0.14],
                    ),
                ],
                gust_strength: 0.35,
                gust_period: 60.0,
                wander: 3.0,
                flutter: 0.2,
                flutter_period: 24.0,
                ..base.clone()
            },
        ),
        (
            "Rolling folds",
            Params {
                // Ridged crests (docs/model.md §9.8): folds running across the cape.
                emitters: base
                    .emitters
                    .iter()
                    .map(|e| EmitterParams {
                        spacing: 0.28,
                        weight: [0.16, 0.22],
                        ridge: 3.0,
                        ..e.clone()
                    })
                    .collect(),
                ..base
            },
        ),
    ]
}
