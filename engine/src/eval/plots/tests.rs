//! Each plot written to a temporary folder, decoded back and checked for size and ink;
//! bad shapes refused before anything is drawn.

use std::path::PathBuf;

use tiny_skia::Pixmap;

use super::*;

/// A fresh folder under the system's temporary one, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    /// The folder for test `name` (this process's own).
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("heroic-plots-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temporary folder");
        Self(dir)
    }

    /// `file` inside the folder.
    fn join(&self, file: &str) -> PathBuf {
        self.0.join(file)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Decodes the PNG at `path`, checks its size, and counts pixels of `rgb` in it.
fn decoded_count(path: &Path, rgb: RGBColor) -> usize {
    let bytes = std::fs::read(path).expect("plot written");
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "PNG signature");
    let picture = Pixmap::decode_png(&bytes).expect("PNG decodes");
    assert_eq!(
        (picture.width(), picture.height()),
        (PLOT_WIDTH_PX, PLOT_HEIGHT_PX)
    );
    let RGBColor(r, g, b) = rgb;
    picture
        .data()
        .chunks_exact(4)
        .filter(|p| p == &[r, g, b, 255])
        .count()
}

/// Three tiers, three methods; every method's colour fills a good share of the picture.
#[test]
fn success_bars_writes_png() {
    let rows = [[258, 222, 194], [229, 192, 171], [246, 197, 180]];
    let cells: Vec<Vec<RateCell>> = rows
        .iter()
        .map(|row| {
            row.iter()
                .filter_map(|&k| RateCell::wilson(k, 300))
                .collect()
        })
        .collect();
    let chart = SuccessBars {
        title: "HEROIC-Lite success (n = 300)",
        tiers: &["standard", "forest", "usar"],
        methods: &["HEROIC", "random", "lawnmower"],
        cells: &cells,
    };
    let dir = Scratch::new("success");
    let path = dir.join("success.png");
    success_bars(&path, &chart).expect("drawn");
    for m in 0..3 {
        assert!(decoded_count(&path, colour(m)) > 5_000, "method {m}'s bars");
    }
    let ragged = SuccessBars {
        cells: &cells[..2],
        ..chart
    };
    assert!(
        success_bars(&path, &ragged).is_err(),
        "two rows for three tiers"
    );
}

/// Two tiers' curves over four drop levels are drawn; unsorted levels are refused.
#[test]
fn degradation_curves_writes_png() {
    let cell = |k| RateCell::wilson(k, 100).expect("cell");
    let series = [
        ("standard", vec![cell(80), cell(78), cell(70), cell(55)]),
        ("disaster", vec![cell(60), cell(57), cell(45), cell(30)]),
    ];
    let chart = DegradationCurves {
        title: "success against drop",
        x_desc: "deliveries dropped (%)",
        xs: &[0.0, 10.0, 30.0, 50.0],
        series: &series,
    };
    let dir = Scratch::new("degradation");
    let path = dir.join("drop.png");
    degradation_curves(&path, &chart).expect("drawn");
    for s in 0..2 {
        assert!(decoded_count(&path, colour(s)) > 1_000, "series {s}'s line");
    }
    let unsorted = DegradationCurves {
        xs: &[0.0, 30.0, 10.0, 50.0],
        ..chart
    };
    assert!(degradation_curves(&path, &unsorted).is_err());
}

/// Two methods' curves are drawn; a series without episodes is refused.
#[test]
fn survival_curves_writes_png() {
    let heroic = [Some(129.0), Some(90.0), Some(300.0), None, Some(45.0)];
    let random: Vec<Option<f64>> = (0..40)
        .map(|i| (i % 3 != 0).then_some(20.0 * i as f64))
        .collect();
    let series = [("HEROIC", &heroic[..]), ("random", &random[..])];
    let chart = SurvivalCurves {
        legend: "method",
        title: "standard tier",
        series: &series,
        censor_s: 900.0,
    };
    let dir = Scratch::new("survival");
    let path = dir.join("survival.png");
    survival_curves(&path, &chart).expect("drawn");
    assert!(decoded_count(&path, colour(0)) > 500, "HEROIC's curve");
    assert!(decoded_count(&path, colour(1)) > 500, "random's curve");
    let empty = [("HEROIC", &heroic[..]), ("none", &[][..])];
    assert!(survival_curves(
        &path,
        &SurvivalCurves {
            series: &empty,
            ..chart
        }
    )
    .is_err());
    assert!(survival_curves(
        &path,
        &SurvivalCurves {
            censor_s: 0.0,
            ..chart
        }
    )
    .is_err());
}

/// Stacked causes: every cause with a count shows; a row of the wrong length is refused.
#[test]
fn failure_causes_writes_png() {
    let counts = vec![vec![20, 12, 10], vec![40, 18, 20], vec![0, 50, 56]];
    let chart = FailureCauses {
        title: "why episodes failed",
        methods: &["HEROIC", "random", "frontier"],
        causes: &["timeout", "wrong claim", "never arrived"],
        counts: &counts,
    };
    let dir = Scratch::new("causes");
    let path = dir.join("causes.png");
    failure_causes(&path, &chart).expect("drawn");
    for c in 0..3 {
        assert!(
            decoded_count(&path, colour(c)) > 2_000,
            "cause {c}'s segments"
        );
    }
    let short = vec![vec![1, 2, 3], vec![1, 2], vec![1, 2, 3]];
    assert!(failure_causes(
        &path,
        &FailureCauses {
            counts: &short,
            ..chart
        }
    )
    .is_err());
}

/// A folder that does not exist is an error, not a panic.
#[test]
fn unwritable_path_is_an_error() {
    let counts = vec![vec![1]];
    let chart = FailureCauses {
        title: "t",
        methods: &["m"],
        causes: &["c"],
        counts: &counts,
    };
    let dir = Scratch::new("missing");
    let path = dir.join("no/such/folder/causes.png");
    assert!(failure_causes(&path, &chart).is_err());
}
