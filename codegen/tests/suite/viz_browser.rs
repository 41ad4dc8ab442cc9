//! The HTML viewer in headless Chromium (software WebGL): the page is loaded
//! at two times (`#t=0`, `#t=5`) and with x-ray on, screenshots are decoded,
//! and the 3-D view must be neither blank nor the same in any two of them.
//!
//! Skips with a notice when no Chromium is installed and `CI` is not set; in
//! CI a missing browser fails the test (.ci/run installs Debian's `chromium`).
#![cfg(feature = "cli")]

use crate::viz_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use eomgen::viz::{self, AnimationOptions, Samples};
use viz_support::*;

fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|name| std::env::split_paths(&path).map(move |dir| dir.join(name)))
        .find(|p| p.is_file())
}

/// Runs headless Chromium on `url` and returns the screenshot's RGB pixels (800 x 600).
fn screenshot(chromium: &Path, url: &str, out: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let profile = out.with_extension("profile");
    let _ = std::fs::remove_dir_all(&profile);
    let _ = std::fs::remove_file(out);
    let mut child = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--window-size=800,600",
            "--virtual-time-budget=3000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--screenshot={}", out.display()))
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    let deadline = Instant::now() + Duration::from_secs(90);
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for chromium") {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within 90 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let mut stderr = String::new();
    if let Some(mut e) = child.stderr.take() {
        use std::io::Read;
        let _ = e.read_to_string(&mut stderr);
    }
    assert!(out.is_file(), "no screenshot from chromium ({status}); stderr:\n{stderr}");
    let _ = std::fs::remove_dir_all(&profile);

    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(out).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert!(channels >= 3, "unexpected colour type {:?}", info.color_type);
    let pixels = buf[..info.buffer_size()].chunks(channels).map(|p| [p[0], p[1], p[2]]).collect();
    (info.width, info.height, pixels)
}

/// The 3-D view only: everything above the control bar.
fn view_region(width: u32, height: u32, pixels: &[[u8; 3]]) -> Vec<[u8; 3]> {
    let rows = (height as usize * 8) / 10;
    pixels[..rows * width as usize].to_vec()
}

fn variance(pixels: &[[u8; 3]]) -> f64 {
    let lum: Vec<f64> = pixels.iter().map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0).collect();
    let mean = lum.iter().sum::<f64>() / lum.len() as f64;
    lum.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / lum.len() as f64
}

#[test]
fn viewer_renders_and_animates_in_headless_chromium() {
    let Some(chromium) = find_chromium() else {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but no chromium is installed (.ci/run should install Debian's `chromium`)");
        }
        eprintln!("NOTICE: skipping the headless-browser viewer test: chromium is not installed");
        return;
    };
    let dir = temp_dir("browser");
    let m = model();
    let samples = Samples::from_csv_str(&m, &csv(201, 10.0)).unwrap();
    let page = viz::write_viewer(&m, &samples, &dir, &AnimationOptions::default()).unwrap();
    let url = format!("file://{}", page.canonicalize().unwrap().display());

    let (w, h, at_0) = screenshot(&chromium, &format!("{url}#t=0"), &dir.join("t0.png"));
    assert_eq!((w, h), (800, 600));
    let (_, _, at_5) = screenshot(&chromium, &format!("{url}#t=5"), &dir.join("t5.png"));
    let (view_0, view_5) = (view_region(w, h, &at_0), view_region(w, h, &at_5));

    // Not blank: the background is one flat colour; the bodies are shaded.
    let background = [30u8, 33, 40];
    let lit = |v: &[[u8; 3]]| v.iter().filter(|p| p.iter().zip(background).any(|(a, b)| a.abs_diff(b) > 24)).count();
    for (name, view) in [("t=0", &view_0), ("t=5", &view_5)] {
        let var = variance(view);
        let drawn = lit(view);
        assert!(var > 20.0, "{name}: view looks blank (luminance variance {var:.1})");
        assert!(drawn > view.len() / 100, "{name}: only {drawn} pixels differ from the background");
    }
    // The bus has turned by 1.5 rad and the wheel by 25 rad between the two frames.
    let changed = differing(&view_0, &view_5);
    assert!(changed > view_0.len() / 200, "the frames at t=0 and t=5 barely differ ({changed} pixels)");

    // The x-ray toggle (from the hash) makes the bodies translucent.
    let (_, _, xray) = screenshot(&chromium, &format!("{url}#t=5&xray=1"), &dir.join("t5-xray.png"));
    let changed = differing(&view_5, &view_region(w, h, &xray));
    assert!(changed > view_5.len() / 200, "x-ray view barely differs ({changed} pixels)");
}

fn differing(a: &[[u8; 3]], b: &[[u8; 3]]) -> usize {
    a.iter().zip(b).filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > 24)).count()
}

/// An imported robot with STL meshes (tests/urdf: finger_edu of
/// example-robot-data, three link meshes present, the base's missing): the
/// page shows the meshes, and they move with the joints.
#[test]
fn viewer_shows_the_meshes_of_an_imported_robot() {
    let Some(chromium) = find_chromium() else {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but no chromium is installed (.ci/run should install Debian's `chromium`)");
        }
        eprintln!("NOTICE: skipping the headless-browser mesh test: chromium is not installed");
        return;
    };
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/urdf/example-robot-data/robots/finger_edu_description/robots/finger_edu.urdf");
    let imported = eomgen::import::import_urdf_file(&urdf, &Default::default()).unwrap_or_else(|e| panic!("{e}"));
    let m = imported.model;
    // Only the meshes (not the inertia-equivalent box standing in for the missing base meshes).
    let meshes_only = viz::Visuals {
        items: imported.visuals.items.into_iter().filter(|v| matches!(v.geometry, viz::Geometry::Mesh { .. })).collect(),
    };
    let (drawing, notes) = viz::Drawing::load(&m, &meshes_only);
    assert!(notes.is_empty(), "{notes:?}");
    let meshed: usize = drawing.bodies.iter().flatten().filter(|p| p.mesh.indices.len() > 300).count();
    assert_eq!(meshed, 3, "the three link meshes are read");
    // Two configurations: all joints at 0, then bent.
    let samples = Samples {
        times: vec![0.0, 1.0],
        q: vec![vec![0.0; m.nq()], vec![1.0, -1.2, 1.5]],
        v: None,
        energy: None,
        linear_momentum: None,
        angular_momentum: None,
    };
    let dir = temp_dir("browser-meshes");
    let with_meshes = AnimationOptions { drawing: Some(drawing), ..AnimationOptions::default() };
    let page = viz::write_viewer(&m, &samples, &dir, &with_meshes).unwrap();
    let url = format!("file://{}", page.canonicalize().unwrap().display());
    // Body frames and trail off: what is drawn is the meshes (and the small world triad).
    let (w, h, at_0) = screenshot(&chromium, &format!("{url}#t=0&frames=0&trail=0"), &dir.join("m0.png"));
    let (_, _, at_1) = screenshot(&chromium, &format!("{url}#t=1&frames=0&trail=0"), &dir.join("m1.png"));
    let background = [30u8, 33, 40];
    let lit = |v: &[[u8; 3]]| v.iter().filter(|p| p.iter().zip(background).any(|(a, b)| a.abs_diff(b) > 24)).count();
    let (view_0, view_1) = (view_region(w, h, &at_0), view_region(w, h, &at_1));
    for (name, view) in [("t=0", &view_0), ("t=1", &view_1)] {
        assert!(lit(view) > view.len() / 500, "{name}: only {} pixels drawn: no meshes", lit(view));
        assert!(variance(view) > 20.0, "{name}: the meshes are not shaded");
    }
    let changed = differing(&view_0, &view_1);
    assert!(changed > view_0.len() / 200, "the bent finger looks the same ({changed} pixels)");
}
