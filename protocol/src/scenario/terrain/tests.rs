//! The terrain section: its validation, kinds and height formulas.

use super::*;

fn parse(text: &str) -> TerrainSection {
    toml::from_str(text).expect(text)
}

#[test]
fn every_bad_terrain_value_is_refused_with_its_field_named() {
    for (text, field) in [
        ("slope = 31.0", "world.terrain.slope"),
        ("slope = -1.0", "world.terrain.slope"),
        ("slope_direction = 400.0", "world.terrain.slope_direction"),
        (
            "kind = \"rough\"\namplitude = 0.1",
            "world.terrain.amplitude",
        ),
        (
            "kind = \"rough\"\nwavelength = 0.01",
            "world.terrain.wavelength",
        ),
        ("kind = \"steps\"\nheight = -0.01", "world.terrain.height"),
        ("kind = \"steps\"\nspacing = 0.0", "world.terrain.spacing"),
        ("kind = \"steps\"\nextent = 0.5", "world.terrain.extent"),
        ("amplitude = 0.01", "world.terrain.amplitude"),
        ("kind = \"steps\"\nseed = 3", "world.terrain.seed"),
        ("kind = \"rough\"\nspacing = 0.3", "world.terrain.spacing"),
        ("extent = 5.0", "world.terrain.extent"),
        (
            "kind = \"rough\"\nwavelength = 0.05\nextent = 100.0",
            "world.terrain.extent",
        ),
        (
            "kind = \"steps\"\nspacing = 0.05\nextent = 200.0",
            "world.terrain.extent",
        ),
    ] {
        let err = parse(text).validate().expect_err(text);
        assert_eq!(err.field, field, "{text}: {err}");
    }
    assert!(toml::from_str::<TerrainSection>("kind = \"hills\"").is_err());
    assert!(toml::from_str::<TerrainSection>("angle = 5.0").is_err());
}

#[test]
fn an_empty_table_is_todays_flat_level_ground() {
    let t = parse("").terrain();
    assert!(t.is_flat_and_level());
    assert_eq!(t, Terrain::default());
    assert_eq!(t.up(), [0.0, 0.0, 1.0]);
}

#[test]
fn the_recorded_section_gives_back_the_same_terrain() {
    for text in [
        "",
        "slope = 10.0\nslope_direction = 90.0",
        "kind = \"rough\"\namplitude = 0.02\nseed = 7",
        "kind = \"steps\"\nheight = 0.02",
    ] {
        let t = parse(text).terrain();
        let back = t.to_section();
        back.validate().expect(text);
        assert_eq!(back.terrain(), t, "{text}");
    }
}

#[test]
fn gravity_on_a_slope_pulls_downhill_by_the_sine_of_the_angle() {
    let t = parse("slope = 30.0\nslope_direction = 90.0").terrain();
    let up = t.up();
    // Uphill is +y: gravity (-g up) pulls towards -y with g sin 30 = g / 2.
    assert!(up[0].abs() < 1e-12);
    assert!((up[1] - 0.5).abs() < 1e-12);
    assert!((up[2] - 30f64.to_radians().cos()).abs() < 1e-12);
}

#[test]
fn the_rough_relief_has_the_rms_of_one_sinusoid_and_peaks_within_twice_the_amplitude() {
    let relief = parse("kind = \"rough\"\namplitude = 0.01\nwavelength = 0.2\nextent = 40.0")
        .terrain()
        .relief;
    let (mut sum2, mut peak, mut n) = (0.0, 0.0f64, 0.0);
    for i in 0..400 {
        for j in 0..400 {
            let h = relief.height(-10.0 + 0.05 * i as f64, -10.0 + 0.05 * j as f64);
            sum2 += h * h;
            peak = peak.max(h.abs());
            n += 1.0;
        }
    }
    let rms = (sum2 / n).sqrt();
    // Four waves of amplitude A / 2 with distinct headings: mean square 4 (A/2)^2 / 2.
    assert!((rms - 0.01 / 2f64.sqrt()).abs() < 0.1 * 0.01, "rms {rms}");
    assert!(peak <= 0.02 && peak > 0.01, "peak {peak}");
    assert_eq!(relief.height(30.0, 0.0), -0.02);
}

#[test]
fn the_staircase_rises_one_step_per_spacing_from_level_zero_at_the_start() {
    let relief = parse("kind = \"steps\"\nheight = 0.01\nspacing = 0.2\nextent = 2.0")
        .terrain()
        .relief;
    assert_eq!(relief.height(0.0, 0.0), 0.0);
    assert_eq!(relief.height(0.09, 0.5), 0.0);
    assert!((relief.height(0.11, 0.0) - 0.01).abs() < 1e-12);
    assert!((relief.height(-0.35, 0.0) + 0.02).abs() < 1e-12);
    // Steps -4 ..= 4 fill x in [-0.9, 0.9]; beyond, the lowest level.
    assert_eq!(relief.last_step(), 4);
    assert!((relief.height(0.89, 0.0) - 0.04).abs() < 1e-12);
    assert!((relief.height(1.5, 0.0) + 0.04).abs() < 1e-12);
}
