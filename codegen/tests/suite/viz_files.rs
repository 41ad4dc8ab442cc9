//! Plots, glTF animation and viewer page of a known trajectory: the files are
//! read back (PNG decoded, glTF parsed by the `gltf` crate) and checked.
#![cfg(feature = "cli")]

use crate::viz_support;

use std::collections::BTreeSet;

use eomgen::viz::{self, AnimationOptions, Samples, VizError};
use viz_support::*;

fn samples(n: usize, t_end: f64) -> Samples {
    Samples::from_csv_str(&model(), &csv(n, t_end)).expect("csv parses")
}

#[test]
fn csv_is_read_by_column_name() {
    let m = model();
    let s = samples(11, 10.0);
    assert_eq!(s.len(), 11);
    assert_eq!(s.q[4], q_at(4.0));
    assert_eq!(s.v.as_ref().unwrap()[4], v_at(4.0));
    assert_eq!(s.energy.as_ref().unwrap().len(), 11);
    assert_eq!(s.angular_momentum.as_ref().unwrap()[0], [0.0, 0.0, 20.0]);

    // Reordered columns, an extra column, no momenta, CRLF line ends.
    let names = m.q_names();
    let mut text = format!("extra,{},t\r\n", names.iter().rev().cloned().collect::<Vec<_>>().join(","));
    for t in [0.0, 0.5] {
        let q = q_at(t);
        let row: Vec<String> = q.iter().rev().map(|x| x.to_string()).collect();
        text += &format!("7,{},{t}\r\n", row.join(","));
    }
    let r = Samples::from_csv_str(&m, &text).expect("reordered csv parses");
    assert_eq!(r.q[1], q_at(0.5));
    assert!(r.v.is_none() && r.energy.is_none() && r.angular_momentum.is_none());
}

#[test]
fn csv_errors_name_the_problem() {
    let m = model();
    let err = Samples::from_csv_str(&m, "t,base.x\n0,1\n").unwrap_err();
    match &err {
        VizError::MissingColumns { missing, .. } => {
            assert!(missing.contains(&"wheel_x.angle".to_string()) && !missing.contains(&"base.x".to_string()))
        }
        other => panic!("unexpected {other:?}"),
    }
    let mut text = csv(3, 1.0);
    text = text.replacen("\n0.5,", "\n0.5x,", 1);
    let err = Samples::from_csv_str(&m, &text).unwrap_err().to_string();
    assert!(err.contains("line 3") && err.contains("`t`") && err.contains("0.5x"), "{err}");
    let short: String = csv(3, 1.0).lines().take(2).map(|l| l.to_string() + "\n").collect::<String>() + "1,2\n";
    assert!(Samples::from_csv_str(&m, &short).unwrap_err().to_string().contains("line 3"));
    let backwards = csv(3, 1.0).replacen("\n1,", "\n0.25,", 1);
    assert!(Samples::from_csv_str(&m, &backwards).unwrap_err().to_string().contains("earlier"));
    assert!(Samples::from_csv_str(&m, "").is_err());
    assert!(Samples::from_csv_file(&m, "/nonexistent/trajectory.csv").unwrap_err().to_string().contains("/nonexistent"));
}

#[test]
fn plots_are_written_as_png_and_svg() {
    let dir = temp_dir("plots");
    let files = viz::plot_trajectory(&model(), &samples(401, 20.0), &dir).expect("plots");
    let names: BTreeSet<String> = files.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    for stem in ["attitude_base", "body_rates", "translation", "joint_angles", "joint_rates", "conservation"] {
        assert!(names.contains(&format!("{stem}.png")) && names.contains(&format!("{stem}.svg")), "{stem} in {names:?}");
    }
    assert_eq!(files.len(), 12);

    // The attitude PNG: two panels of 1280 px width, mostly white, with drawn content.
    let png = dir.join("attitude_base.png");
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1280, 860));
    let channels = info.color_type.samples();
    let pixels = buf.chunks(channels).count();
    let coloured = buf.chunks(channels).filter(|p| !(p[0] == p[1] && p[1] == p[2])).count();
    let dark = buf.chunks(channels).filter(|p| p[0] < 80 && p[1] < 80 && p[2] < 80).count();
    assert!(coloured > pixels / 500, "curves drawn: {coloured} coloured pixels");
    assert!(dark > pixels / 1000, "text and axes drawn: {dark} dark pixels");
    assert!(dark < pixels / 5, "not a dark image");

    // The SVG has labelled axes, the legend entries and the figure title.
    let svg = std::fs::read_to_string(dir.join("attitude_base.svg")).unwrap();
    for text in ["time [s]", "angle [deg]", "yaw", "pitch", "roll", "qs", "Attitude of bus w.r.t. world"] {
        assert!(svg.contains(text), "svg lacks {text:?}");
    }
    let conservation = std::fs::read_to_string(dir.join("conservation.svg")).unwrap();
    assert!(conservation.contains("(E - E0) / |E0|") && conservation.contains("relative drift [-]"));
    let rates = std::fs::read_to_string(dir.join("joint_rates.svg")).unwrap();
    assert!(rates.contains("wheel_x") && rates.contains("rate [rad/s]"));
}

#[test]
fn euler_angles_in_the_plot_follow_the_quaternion() {
    // Yaw grows at YAW_RATE for 20 s: 0.3 rad/s * 20 s = 343.8 deg, beyond
    // the ±180 wrap; the unwrapped yaw curve reaches it (axis labels show it).
    let dir = temp_dir("euler");
    viz::plot_trajectory(&model(), &samples(401, 20.0), &dir).unwrap();
    let svg = std::fs::read_to_string(dir.join("attitude_base.svg")).unwrap();
    // The Euler panel's y-axis runs past 300 deg (ticks are multiples of 50 or 100).
    let ticks: Vec<f64> = svg_texts(&svg).iter().filter_map(|t| t.parse().ok()).collect();
    assert!(ticks.iter().any(|t| (300.0..=400.0).contains(t)), "yaw axis does not reach 300 deg: {ticks:?}");
    assert!(!ticks.iter().any(|&t| t > 400.0), "axis beyond the data: {ticks:?}");
}

/// The contents of the `<text>` elements of an SVG, trimmed.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text").skip(1).filter_map(|rest| {
        let body = &rest[rest.find('>')? + 1..];
        Some(body[..body.find("</text>")?].trim().to_string())
    }).collect()
}

/// Reads `accessor` as f32 values (tightly packed float accessor).
fn floats(accessor: &gltf::Accessor, blob: &[u8]) -> Vec<f32> {
    let view = accessor.view().expect("accessor has a view");
    let start = view.offset() + accessor.offset();
    let len = accessor.count() * accessor.dimensions().multiplicity() * 4;
    blob[start..start + len].chunks(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
}

#[test]
fn glb_reads_back_with_nodes_channels_and_poses() {
    let m = model();
    let (n, t_end) = (101, 10.0);
    let dir = temp_dir("glb");
    let path = viz::write_glb(&m, &samples(n, t_end), &dir, &AnimationOptions::default()).expect("glb");
    let bytes = std::fs::read(&path).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).expect("valid glTF");
    let blob = gltf.blob.as_deref().expect("binary chunk");
    let doc = &gltf.document;

    assert_eq!(doc.nodes().count(), m.bodies.len() + 1);
    let world = doc.nodes().find(|n| n.name() == Some("world")).unwrap();
    assert_eq!(world.children().count(), 3);
    let names: Vec<&str> = world.children().map(|n| n.name().unwrap()).collect();
    assert_eq!(names, ["bus", "wheel", "tip"]);
    for node in world.children() {
        let mesh = node.mesh().expect("every body has a mesh");
        let prim = mesh.primitives().next().unwrap();
        assert!(prim.get(&gltf::Semantic::Normals).is_some());
        assert_eq!(prim.mode(), gltf::mesh::Mode::Triangles);
    }
    let colours: BTreeSet<String> = doc
        .materials()
        .map(|mat| format!("{:?}", mat.pbr_metallic_roughness().base_color_factor()))
        .collect();
    assert_eq!(colours.len(), 3, "one colour per body");

    // The bus mesh is its box: bounds ±(0.5, 0.4, 0.3).
    let bus = world.children().next().unwrap();
    let bounds = bus.mesh().unwrap().primitives().next().unwrap().bounding_box();
    assert_eq!(bounds.max, [0.5, 0.4, 0.3]);

    let anim = doc.animations().next().expect("one animation");
    assert_eq!(anim.channels().count(), 2 * m.bodies.len());
    let k = 37; // sample index; keyframe times are seconds from the first sample
    let t = t_end * k as f64 / (n - 1) as f64;
    let half = 0.5 * YAW_RATE * t;
    let bus_q = [0.0, 0.0, half.sin(), half.cos()];
    let (ha, ca) = (0.5 * WHEEL_RATE * t).sin_cos();
    let wheel_q = quat_mul(bus_q, [ha, 0.0, 0.0, ca]);
    // wheel origin = bus origin + R_bus [0.6, 0, 0]
    let (s, c) = (YAW_RATE * t).sin_cos();
    let wheel_p = [DRIFT * t + 0.6 * c, 0.6 * s, 0.0];
    // tip = bus origin + R_bus [0, 1.5, 0]
    let tip_p = [DRIFT * t - 1.5 * s, 1.5 * c, 0.0];
    for channel in anim.channels() {
        let node = channel.target().node().name().unwrap().to_string();
        let input = floats(&channel.sampler().input(), blob);
        assert_eq!(input.len(), n);
        assert!(input.windows(2).all(|w| w[1] > w[0]));
        assert!((input[k] as f64 - t).abs() < 1e-5);
        assert_eq!(channel.sampler().interpolation(), gltf::animation::Interpolation::Linear);
        let out = floats(&channel.sampler().output(), blob);
        let expect: Vec<f64> = match (node.as_str(), channel.target().property()) {
            ("bus", gltf::animation::Property::Rotation) => bus_q.to_vec(),
            ("bus", gltf::animation::Property::Translation) => vec![DRIFT * t, 0.0, 0.0],
            ("wheel", gltf::animation::Property::Rotation) => wheel_q.to_vec(),
            ("wheel", gltf::animation::Property::Translation) => wheel_p.to_vec(),
            ("tip", gltf::animation::Property::Rotation) => bus_q.to_vec(),
            ("tip", gltf::animation::Property::Translation) => tip_p.to_vec(),
            other => panic!("unexpected channel {other:?}"),
        };
        let got = &out[k * expect.len()..(k + 1) * expect.len()];
        // Quaternions are compared up to sign (q and -q are the same rotation).
        let sign = if expect.len() == 4 && expect.iter().zip(got).map(|(e, g)| e * *g as f64).sum::<f64>() < 0.0 {
            -1.0
        } else {
            1.0
        };
        for (e, g) in expect.iter().zip(got) {
            assert!((sign * e - *g as f64).abs() < 1e-5, "{node} {:?}: {got:?} vs {expect:?}", channel.target().property());
        }
    }
}

#[test]
fn long_trajectories_are_thinned_to_max_frames() {
    let m = model();
    let options = AnimationOptions { max_frames: 50, ..AnimationOptions::default() };
    let bytes = viz::glb_bytes(&m, &samples(1001, 10.0), &options).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    let anim = gltf.document.animations().next().unwrap();
    let input = anim.channels().next().unwrap().sampler().input();
    assert_eq!(input.count(), 50);
    assert_eq!(input.max().unwrap().as_array().unwrap()[0].as_f64().unwrap(), 10.0);
}

#[test]
fn viewer_page_is_self_contained() {
    let m = model();
    let dir = temp_dir("viewer");
    let path = viz::write_viewer(&m, &samples(21, 2.0), &dir, &AnimationOptions::default()).unwrap();
    let html = std::fs::read_to_string(path).unwrap();
    assert!(!html.contains("http://") && !html.contains("https://"), "no network references");
    assert!(!html.contains("{{"), "every placeholder filled");
    let start = html.find("<script id=\"trajectory\" type=\"application/json\">").unwrap();
    let json_start = html[start..].find('>').unwrap() + start + 1;
    let json_end = html[json_start..].find("</script>").unwrap() + json_start;
    let data: serde_json::Value = serde_json::from_str(&html[json_start..json_end]).expect("embedded JSON");
    assert_eq!(data["times"].as_array().unwrap().len(), 21);
    let bodies = data["bodies"].as_array().unwrap();
    assert_eq!(bodies.len(), 3);
    assert_eq!(bodies[1]["translation"].as_array().unwrap().len(), 21 * 3);
    assert_eq!(bodies[1]["rotation"].as_array().unwrap().len(), 21 * 4);
    for id in ["play", "slider", "speed", "frames", "trail", "xray"] {
        assert!(html.contains(&format!("id=\"{id}\"")), "control {id}");
    }
}

#[test]
fn mismatched_trajectories_are_errors_not_panics() {
    let m = model();
    let mut s = samples(3, 1.0);
    s.q[1].pop();
    assert!(viz::glb_bytes(&m, &s, &AnimationOptions::default()).is_err());
    let mut s = samples(3, 1.0);
    s.q[2][0] = f64::NAN;
    let err = viz::viewer_html(&m, &s, &AnimationOptions::default()).unwrap_err().to_string();
    assert!(err.contains("base.x"), "{err}");
    assert!(viz::plot_trajectory(&m, &Samples::default(), temp_dir("empty")).is_err());
}

#[test]
fn plot_and_animate_subcommands_write_their_files() {
    let dir = temp_dir("cli");
    std::fs::write(dir.join("sat.toml"), MODEL).unwrap();
    std::fs::write(dir.join("trajectory.csv"), csv(51, 5.0)).unwrap();
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_eomgen")).current_dir(&dir).args(args).output().unwrap()
    };
    let out = run(&["plot", "trajectory.csv", "--model", "sat.toml", "-o", "plots"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let listed = String::from_utf8(out.stdout).unwrap();
    assert_eq!(listed.lines().count(), 12);
    for line in listed.lines() {
        assert!(dir.join(line).is_file(), "{line} listed but missing");
    }
    let out = run(&["animate", "trajectory.csv", "--model", "sat.toml"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(dir.join("animation.glb").is_file() && dir.join("viewer.html").is_file());

    // Problems are reported, not panicked on.
    let out = run(&["animate", "missing.csv", "--model", "sat.toml"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.csv"));
    std::fs::write(dir.join("bad.csv"), "t,x\n0,1\n").unwrap();
    let out = run(&["plot", "bad.csv", "--model", "sat.toml"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("base.qs"));
}

#[test]
fn animate_default_keyframe_limit_is_the_library_default() {
    use clap::Parser;
    let cli = eomgen::cli::Cli::try_parse_from(["eomgen", "animate", "t.csv", "--model", "m.toml"]).unwrap();
    match cli.command {
        eomgen::cli::Command::Animate(args) => {
            assert_eq!(args.max_frames as usize, AnimationOptions::default().max_frames)
        }
        other => panic!("parsed as {other:?}"),
    }
}

#[test]
fn samples_come_from_an_in_memory_trajectory() {
    use eomgen_runtime::simulate::{ColumnNames, Trajectory};
    let m = model();
    let times = vec![0.0, 1.0, 2.0];
    let mut states = Vec::new();
    for &t in &times {
        states.extend(q_at(t));
        states.extend(v_at(t));
    }
    let trajectory = Trajectory {
        nq: m.nq(),
        nv: m.nv(),
        nu: m.nu(),
        names: ColumnNames { q: m.q_names(), v: m.v_names(), u: m.u_names() },
        inputs: vec![0.0; 3 * m.nu()],
        energy: vec![1.0, 1.0, 1.0],
        angular_momentum: vec![[0.0, 0.0, 2.0]; 3],
        linear_momentum: vec![[0.5, 0.0, 0.0]; 3],
        times,
        states,
        ..Default::default()
    };
    let s = Samples::from_trajectory(&m, &trajectory).unwrap();
    assert_eq!(s.q[2], q_at(2.0));
    assert_eq!(s.v.as_ref().unwrap()[1], v_at(1.0));
    assert_eq!(s.energy.as_deref(), Some(&[1.0, 1.0, 1.0][..]));
    assert!(viz::glb_bytes(&m, &s, &AnimationOptions::default()).is_ok());

    let mut renamed = trajectory.clone();
    renamed.names.q[0] = "other.x".into();
    assert!(Samples::from_trajectory(&m, &renamed).unwrap_err().to_string().contains("other.x"));
    let mut resized = trajectory;
    resized.nq -= 1;
    assert!(Samples::from_trajectory(&m, &resized).is_err());
}

/// An imported robot with meshes: each mesh is a primitive of its body's glTF
/// mesh with its own material, its vertices are the STL file's (scaled and
/// placed), and the bodies without visuals (massless frames) have no mesh.
#[test]
fn glb_embeds_the_meshes_of_an_imported_robot() {
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/urdf/example-robot-data/robots/finger_edu_description/robots/finger_edu.urdf");
    let imported = eomgen::import::import_urdf_file(&urdf, &Default::default()).unwrap_or_else(|e| panic!("{e}"));
    let m = imported.model;
    let (drawing, notes) = viz::Drawing::load(&m, &imported.visuals);
    assert!(notes.is_empty(), "{notes:?}");
    let samples = Samples { times: vec![0.0, 1.0], q: vec![vec![0.0; m.nq()], vec![0.5; m.nq()]], v: None, energy: None, linear_momentum: None, angular_momentum: None };
    let options = AnimationOptions { drawing: Some(drawing.clone()), ..AnimationOptions::default() };
    let bytes = viz::glb_bytes(&m, &samples, &options).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).expect("valid glTF");
    let doc = &gltf.document;
    for (body, parts) in m.bodies.iter().zip(&drawing.bodies) {
        let node = doc.nodes().find(|n| n.name() == Some(body.name.as_str())).unwrap();
        match node.mesh() {
            None => assert!(parts.is_empty(), "{}", body.name),
            Some(mesh) => {
                assert_eq!(mesh.primitives().count(), parts.len(), "{}", body.name);
                for (prim, part) in mesh.primitives().zip(parts) {
                    assert_eq!(prim.indices().unwrap().count(), part.mesh.indices.len());
                    assert!(prim.material().index().is_some());
                }
            }
        }
    }
    // the upper link's mesh is the STL file's triangles (small enough not to be decimated)
    let stl = viz::read_mesh(&urdf.parent().unwrap().join("../meshes/upper_link.stl")).unwrap();
    let upper = m.bodies.iter().position(|b| b.name == "finger_upper_link").unwrap();
    let triangles: usize = drawing.bodies[upper].iter().map(|p| p.mesh.indices.len() / 3).sum();
    assert_eq!(triangles, stl[0].triangles.len());
}
