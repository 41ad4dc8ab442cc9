//! Triangle meshes from files: STL (binary and ASCII, `stl_io`), Wavefront OBJ
//! with its `.mtl` colours (`tobj`), Collada `.dae` with its material colours
//! (`mesh-loader`, which also applies the file's `<unit>`); and vertex-clustering
//! decimation for meshes too large to embed.

use std::collections::HashMap;
use std::path::Path;

/// Indexed triangles of one material, in the file's own frame and units.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RawMesh {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Vertex indices, counter-clockwise.
    pub triangles: Vec<[u32; 3]>,
    /// The file's diffuse colour for these triangles, if it has one.
    pub color: Option<[f32; 4]>,
}

/// Reads a mesh file by its extension (case-insensitive): one [`RawMesh`] per material.
pub fn read_mesh(path: &Path) -> Result<Vec<RawMesh>, String> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let meshes = match ext.as_str() {
        "stl" => vec![read_stl(path)?],
        "obj" => read_obj(path)?,
        "dae" => read_collada(path)?,
        _ => return Err(format!("unsupported mesh format `.{ext}` (STL, OBJ and Collada .dae are read)")),
    };
    let count: usize = meshes.iter().map(|m| m.triangles.len()).sum();
    if count == 0 {
        return Err("the file has no triangles".into());
    }
    Ok(meshes)
}

fn read_stl(path: &Path) -> Result<RawMesh, String> {
    let mut file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mesh = stl_io::read_stl(&mut file).map_err(|e| e.to_string())?;
    let positions = mesh.vertices.iter().map(|v| [v[0], v[1], v[2]]).collect();
    let triangles = mesh.faces.iter().map(|f| f.vertices.map(|i| i as u32)).collect();
    Ok(RawMesh { positions, triangles, color: None })
}

fn read_obj(path: &Path) -> Result<Vec<RawMesh>, String> {
    let options = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
    let (models, materials) = tobj::load_obj(path, &options).map_err(|e| e.to_string())?;
    let materials = materials.unwrap_or_default();
    Ok(models
        .iter()
        .map(|m| {
            let mesh = &m.mesh;
            let color = mesh.material_id.and_then(|i| materials.get(i)).and_then(|mat| mat.diffuse).map(|d| [d[0], d[1], d[2], 1.0]);
            RawMesh {
                positions: mesh.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect(),
                triangles: mesh.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
                color,
            }
        })
        .collect())
}

fn read_collada(path: &Path) -> Result<Vec<RawMesh>, String> {
    let scene = mesh_loader::Loader::default().load_collada(path).map_err(|e| e.to_string())?;
    Ok(scene
        .meshes
        .iter()
        .enumerate()
        .map(|(i, m)| RawMesh {
            positions: m.vertices.clone(),
            triangles: m.faces.clone(),
            color: scene.materials.get(i).and_then(|mat| mat.color.diffuse),
        })
        .collect())
}

/// Vertex clustering: vertices in one cell of a uniform grid over the bounding
/// box merge into their mean; triangles that collapse are dropped. The grid is
/// the finest (halving from 512 cells per side) that leaves at most `target`
/// triangles. Meshes within the target are returned unchanged.
pub fn decimate(mesh: &RawMesh, target: usize) -> RawMesh {
    if mesh.triangles.len() <= target {
        return mesh.clone();
    }
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in &mesh.positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0_f32, f32::max).max(f32::MIN_POSITIVE);
    let mut cells = 512.0_f32;
    loop {
        let clustered = cluster(mesh, lo, extent / cells);
        if clustered.triangles.len() <= target || cells <= 2.0 {
            return clustered;
        }
        cells *= 0.7;
    }
}

fn cluster(mesh: &RawMesh, lo: [f32; 3], cell: f32) -> RawMesh {
    let mut index_of: HashMap<[i32; 3], u32> = HashMap::new();
    let mut sums: Vec<([f64; 3], f64)> = Vec::new();
    let remap: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let key = [0, 1, 2].map(|k| ((p[k] - lo[k]) / cell).floor() as i32);
            let id = *index_of.entry(key).or_insert_with(|| {
                sums.push(([0.0; 3], 0.0));
                (sums.len() - 1) as u32
            });
            let s = &mut sums[id as usize];
            for (sum, &x) in s.0.iter_mut().zip(p) {
                *sum += x as f64;
            }
            s.1 += 1.0;
            id
        })
        .collect();
    let positions = sums.iter().map(|(s, n)| s.map(|x| (x / n) as f32)).collect();
    let mut seen = std::collections::HashSet::new();
    let mut triangles = Vec::new();
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| remap[i as usize]);
        if a == b || b == c || a == c {
            continue;
        }
        let mut key = [a, b, c];
        key.sort_unstable();
        if seen.insert(key) {
            triangles.push([a, b, c]);
        }
    }
    RawMesh { positions, triangles, color: mesh.color }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid of n x n squares in the plane z = 0 (2 n^2 triangles).
    fn sheet(n: u32) -> RawMesh {
        let mut m = RawMesh::default();
        for i in 0..=n {
            for j in 0..=n {
                m.positions.push([i as f32 / n as f32, j as f32 / n as f32, 0.0]);
            }
        }
        for i in 0..n {
            for j in 0..n {
                let a = i * (n + 1) + j;
                m.triangles.push([a, a + n + 1, a + 1]);
                m.triangles.push([a + 1, a + n + 1, a + n + 2]);
            }
        }
        m
    }

    #[test]
    fn decimation_meets_the_target_and_keeps_the_extent() {
        let m = sheet(300);
        assert_eq!(m.triangles.len(), 180_000);
        let d = decimate(&m, 5_000);
        assert!(d.triangles.len() <= 5_000 && d.triangles.len() > 500, "{}", d.triangles.len());
        let xs: Vec<f32> = d.positions.iter().map(|p| p[0]).collect();
        let (min, max) = xs.iter().fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(min < 0.02 && max > 0.98, "{min} {max}");
        assert!(d.triangles.iter().flatten().all(|&i| (i as usize) < d.positions.len()));
        assert_eq!(decimate(&sheet(3), 100), sheet(3));
    }

    #[test]
    fn stl_ascii_and_binary_and_obj_are_read() {
        let dir = std::env::temp_dir().join(format!("eomgen-mesh-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        std::fs::write(dir.join("a.stl"), ascii).unwrap();
        let a = read_mesh(&dir.join("a.stl")).unwrap();
        assert_eq!((a[0].positions.len(), a[0].triangles.len()), (3, 1));
        let mut binary = vec![0u8; 80];
        binary.extend(1u32.to_le_bytes());
        for v in [[0.0f32, 0.0, 1.0], [0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]] {
            binary.extend(v.iter().flat_map(|x| x.to_le_bytes()));
        }
        binary.extend([0u8; 2]);
        std::fs::write(dir.join("b.STL"), &binary).unwrap();
        let b = read_mesh(&dir.join("b.STL")).unwrap();
        assert!(b[0].positions.contains(&[2.0, 0.0, 0.0]));
        std::fs::write(dir.join("c.mtl"), "newmtl red\nKd 0.8 0.1 0.1\n").unwrap();
        std::fs::write(dir.join("c.obj"), "mtllib c.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl red\nf 1 2 3 4\n").unwrap();
        let c = read_mesh(&dir.join("c.obj")).unwrap();
        assert_eq!(c[0].triangles.len(), 2);
        assert_eq!(c[0].color, Some([0.8, 0.1, 0.1, 1.0]));
        assert!(read_mesh(&dir.join("missing.stl")).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
