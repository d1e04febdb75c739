use super::*;

fn draws(spec: LinkSpec, n: usize, seed: u64) -> Vec<Fate> {
    let mut link = Link::new(spec, seed);
    (0..n).map(|_| link.transmit()).collect()
}

fn loss_rate(fates: &[Fate]) -> f64 {
    fates.iter().filter(|f| **f == Fate::Lost).count() as f64 / fates.len() as f64
}

#[test]
fn a_link_with_every_parameter_zero_is_the_plain_bus() {
    for fate in draws(LinkSpec::default(), 10_000, 1) {
        assert_eq!(
            fate,
            Fate::Delivered {
                delay: 0,
                duplicate: None
            }
        );
    }
}

#[test]
fn independent_loss_matches_its_probability_within_four_sigma() {
    let n = 200_000;
    for p in [0.05, 0.3, 0.5] {
        let spec = LinkSpec {
            loss: p,
            ..LinkSpec::default()
        };
        let measured = loss_rate(&draws(spec, n, 7));
        let sigma = (p * (1.0 - p) / n as f64).sqrt();
        assert!(
            (measured - p).abs() < 4.0 * sigma,
            "p {p}: measured {measured}"
        );
    }
}

#[test]
fn bursty_loss_has_the_stationary_rate_and_the_mean_burst_length_of_its_chain() {
    let ge = GilbertElliott {
        p: 0.05,
        r: 0.25,
        loss_good: 0.0,
        loss_bad: 1.0,
    };
    let spec = LinkSpec {
        burst: Some(ge),
        ..LinkSpec::default()
    };
    let fates = draws(spec, 500_000, 3);
    let expected = spec.expected_loss();
    assert!((expected - 0.05 / 0.30).abs() < 1e-12);
    let measured = loss_rate(&fates);
    // Losses are correlated (bursts of mean 4), so the bound is wider than for independent ones.
    assert!(
        (measured - expected).abs() < 0.01,
        "loss {measured} vs {expected}"
    );
    let mut bursts = Vec::new();
    let mut run = 0usize;
    for f in &fates {
        if *f == Fate::Lost {
            run += 1;
        } else if run > 0 {
            bursts.push(run);
            run = 0;
        }
    }
    let mean = bursts.iter().sum::<usize>() as f64 / bursts.len() as f64;
    assert!(
        (mean - 1.0 / ge.r).abs() < 0.1,
        "mean burst {mean} vs {}",
        1.0 / ge.r
    );
}

#[test]
fn latency_is_its_base_plus_an_exponential_tail_in_whole_ticks() {
    let spec = LinkSpec {
        latency: 20.0,
        jitter: 15.0,
        ..LinkSpec::default()
    };
    let delays: Vec<u64> = draws(spec, 200_000, 5)
        .into_iter()
        .map(|f| match f {
            Fate::Delivered { delay, .. } => delay,
            Fate::Lost => panic!("no loss configured"),
        })
        .collect();
    // E[floor((20 + X) / 10)] = 2 + sum_j exp(-10 j / 15), X ~ Exp(mean 15 ms).
    let q = (-10.0f64 / 15.0).exp();
    let expected = 2.0 + q / (1.0 - q);
    let mean = delays.iter().sum::<u64>() as f64 / delays.len() as f64;
    assert!(
        (mean - expected).abs() < 0.02,
        "mean delay {mean} ticks vs {expected}"
    );
    assert_eq!(
        delays.iter().min(),
        Some(&2),
        "never faster than the base latency"
    );
    // The tail: P(delay >= 2 + j) = q^j.
    for j in 1..4u64 {
        let frac = delays.iter().filter(|d| **d >= 2 + j).count() as f64 / delays.len() as f64;
        assert!(
            (frac - q.powi(j as i32)).abs() < 0.01,
            "P(d >= {}) = {frac}",
            2 + j
        );
    }
}

#[test]
fn duplication_and_reordering_happen_at_their_rates() {
    let spec = LinkSpec {
        duplicate: 0.1,
        reorder: 0.2,
        ..LinkSpec::default()
    };
    let fates = draws(spec, 100_000, 9);
    let dup = fates
        .iter()
        .filter(|f| {
            matches!(
                f,
                Fate::Delivered {
                    duplicate: Some(_),
                    ..
                }
            )
        })
        .count() as f64
        / fates.len() as f64;
    let held = fates
        .iter()
        .filter(|f| matches!(f, Fate::Delivered { delay, .. } if *delay > 0))
        .count() as f64
        / fates.len() as f64;
    assert!((dup - 0.1).abs() < 0.005, "duplicates {dup}");
    assert!((held - 0.2).abs() < 0.006, "held back {held}");
}

#[test]
fn each_link_has_its_own_reproducible_stream() {
    let spec = LinkSpec {
        loss: 0.5,
        ..LinkSpec::default()
    };
    let a = draws(spec, 256, link_seed(42, 1, 2));
    assert_eq!(a, draws(spec, 256, link_seed(42, 1, 2)));
    assert_ne!(a, draws(spec, 256, link_seed(42, 2, 1)));
    assert_ne!(a, draws(spec, 256, link_seed(43, 1, 2)));
}

#[test]
fn out_of_range_parameters_are_named() {
    let bad = [
        (
            LinkSpec {
                loss: 1.5,
                ..LinkSpec::default()
            },
            "loss",
        ),
        (
            LinkSpec {
                latency: -1.0,
                ..LinkSpec::default()
            },
            "latency",
        ),
        (
            LinkSpec {
                jitter: f64::NAN,
                ..LinkSpec::default()
            },
            "jitter",
        ),
        (
            LinkSpec {
                burst: Some(GilbertElliott {
                    p: 0.1,
                    r: 0.0,
                    loss_good: 0.0,
                    loss_bad: 1.0,
                }),
                ..LinkSpec::default()
            },
            "burst.r",
        ),
    ];
    for (spec, field) in bad {
        let e = spec.validate().expect_err(field);
        assert_eq!(e.field, field);
        assert!(e.to_string().contains(field));
    }
    let parsed: Result<LinkSpec, _> = toml::from_str("latency = 5.0\nlos = 0.1\n");
    assert!(
        parsed
            .expect_err("unknown field")
            .to_string()
            .contains("los")
    );
}
