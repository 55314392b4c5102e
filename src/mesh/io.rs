//! The user's meshes: glTF 2.0 (`.gltf` with its buffers beside it or in
//! `data:` URIs, and `.glb`) through the `gltf` crate, and OBJ through
//! `tobj`. Every mesh is checked (indices in range, finite positions, a
//! size cap), missing normals are made from the faces (area-weighted) and
//! missing tangents from the UVs (or any vector in the surface where there
//! are none), and the whole is centred and scaled into [−1, 1]³ so that any
//! unit the file uses frames the same way.

use super::geometry::{Mesh, Vertex};
use glam::{DMat4, DVec2, DVec3};
use std::path::Path;

/// The most vertices (after indexing) a mesh may have: 16 M, 768 MiB.
pub const MAX_VERTICES: usize = 1 << 24;
/// The most triangles: 32 M.
pub const MAX_TRIANGLES: usize = 1 << 25;

/// Why a mesh could not be read.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// Reading the file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The glTF parser refused it.
    #[error("not a readable glTF file: {0}")]
    Gltf(String),
    /// The OBJ parser refused it.
    #[error("not a readable OBJ file: {0}")]
    Obj(String),
    /// It parsed, but the data is unusable; the text says how.
    #[error("{0}")]
    Invalid(String),
    /// Neither .gltf, .glb nor .obj.
    #[error("{0}: a mesh must be .gltf, .glb or .obj")]
    Extension(String),
}

type Result<T> = std::result::Result<T, MeshError>;

/// True for the extensions [`load`] reads.
pub fn is_mesh_file(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| ["gltf", "glb", "obj"].contains(&e.to_ascii_lowercase().as_str()))
}

/// Read a mesh file by its extension.
pub fn load(path: &Path) -> Result<Mesh> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let read = |p: &Path| {
        std::fs::read(p).map_err(|source| MeshError::Io {
            path: p.display().to_string(),
            source,
        })
    };
    match ext.as_str() {
        "gltf" | "glb" => from_gltf_bytes(&read(path)?, path.parent()),
        "obj" => from_obj_bytes(&read(path)?),
        _ => Err(MeshError::Extension(path.display().to_string())),
    }
}

/// The JSON of a glTF file (text, or a GLB's first chunk).
fn gltf_json(bytes: &[u8]) -> Option<serde_json::Value> {
    let text = if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes.get(12..16)?.try_into().ok()?) as usize;
        if bytes.get(16..20)? != b"JSON" {
            return None;
        }
        bytes.get(20..20usize.checked_add(len)?)?
    } else {
        bytes
    };
    serde_json::from_slice(text).ok()
}

/// References from mesh primitives to accessors, checked before the glTF
/// crate sees them: gltf-json 1.4 indexes the POSITION accessor unchecked
/// while validating (a panic on a broken file). Unparseable JSON is left
/// to the crate, which reports it.
fn precheck(bytes: &[u8]) -> Result<()> {
    let Some(j) = gltf_json(bytes) else {
        return Ok(());
    };
    let n = j["accessors"].as_array().map_or(0, |a| a.len()) as u64;
    let bad = |v: &serde_json::Value| v.as_u64().is_none_or(|i| i >= n);
    for (mi, m) in j["meshes"].as_array().into_iter().flatten().enumerate() {
        for p in m["primitives"].as_array().into_iter().flatten() {
            let attrs = p["attributes"].as_object();
            let targets = p["targets"].as_array();
            let refs = attrs
                .into_iter()
                .flat_map(|a| a.values())
                .chain(
                    targets
                        .into_iter()
                        .flatten()
                        .filter_map(|t| t.as_object())
                        .flat_map(|t| t.values()),
                )
                .chain(p.get("indices"));
            for r in refs {
                if bad(r) {
                    return Err(MeshError::Invalid(format!(
                        "mesh {mi} refers to accessor {r}, and the file has {n}"
                    )));
                }
            }
        }
    }
    Ok(())
}

/// Decode standard base64 (a glTF `data:` URI's payload).
fn base64(s: &str) -> Option<Vec<u8>> {
    let val = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => (c - b'A') as u32,
            b'a'..=b'z' => (c - b'a' + 26) as u32,
            b'0'..=b'9' => (c - b'0' + 52) as u32,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        })
    };
    let bytes: Vec<u8> = s
        .bytes()
        .filter(|c| !c.is_ascii_whitespace() && *c != b'=')
        .collect();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let mut n = 0u32;
        for (i, c) in chunk.iter().enumerate() {
            n |= val(*c)? << (18 - 6 * i);
        }
        out.push((n >> 16) as u8);
        if chunk.len() > 2 {
            out.push((n >> 8) as u8);
        }
        if chunk.len() > 3 {
            out.push(n as u8);
        }
    }
    Some(out)
}

/// A glTF document (JSON or binary): every triangle primitive of the
/// default scene (or of every mesh when there is no scene), with its
/// nodes' transforms. `dir` is where external buffers are looked for.
pub fn from_gltf_bytes(bytes: &[u8], dir: Option<&Path>) -> Result<Mesh> {
    // The gltf crate asserts some accessor and buffer-view invariants
    // instead of reporting them (found by fuzzing): whatever panics in it
    // is an error about the file, never a crash of the viewer.
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| gltf_import(bytes, dir)))
        .unwrap_or_else(|_| {
            Err(MeshError::Gltf(
                "the glTF reader failed on this file (an accessor or buffer view that does not fit)"
                    .into(),
            ))
        })
}

fn gltf_import(bytes: &[u8], dir: Option<&Path>) -> Result<Mesh> {
    precheck(bytes)?;
    // gltf-json 1.4 indexes some references before checking them; the
    // precheck covers the ones known, and a panic left is still an error.
    let g = std::panic::catch_unwind(|| gltf::Gltf::from_slice(bytes))
        .map_err(|_| MeshError::Gltf("the glTF parser failed on this file".into()))?
        .map_err(|e| MeshError::Gltf(e.to_string()))?;
    let buffers = gltf_buffers(&g, dir)?;
    let mut parts = Parts::default();
    match g.default_scene().or_else(|| g.scenes().next()) {
        Some(scene) => {
            let mut stack: Vec<(gltf::Node<'_>, DMat4)> =
                scene.nodes().map(|n| (n, DMat4::IDENTITY)).collect();
            let mut seen = 0usize;
            while let Some((node, parent)) = stack.pop() {
                seen += 1;
                if seen > 1 << 20 {
                    return Err(MeshError::Invalid("the glTF node tree does not end".into()));
                }
                let local =
                    DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
                let m = parent * local;
                if let Some(mesh) = node.mesh() {
                    add_mesh(&mut parts, &buffers, mesh, m)?;
                }
                stack.extend(node.children().map(|c| (c, m)));
            }
        }
        None => {
            for mesh in g.meshes() {
                add_mesh(&mut parts, &buffers, mesh, DMat4::IDENTITY)?;
            }
        }
    }
    parts.finish()
}

/// The bytes of every buffer `g` names: its binary chunk, a base64 data
/// URI, or a file beside the .gltf in `dir`.
fn gltf_buffers(g: &gltf::Gltf, dir: Option<&Path>) -> Result<Vec<Vec<u8>>> {
    let mut buffers = Vec::new();
    for b in g.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => g.blob.clone().ok_or_else(|| {
                MeshError::Invalid("the glTF names a binary chunk it does not have".into())
            })?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let payload = rest.split_once(";base64,").map(|(_, p)| p).ok_or_else(|| {
                        MeshError::Invalid("a glTF data URI that is not base64".into())
                    })?;
                    base64(payload).ok_or_else(|| {
                        MeshError::Invalid("a glTF data URI with bad base64".into())
                    })?
                } else {
                    let name = Path::new(uri);
                    if name.is_absolute() || uri.contains("..") {
                        return Err(MeshError::Invalid(format!(
                            "glTF buffer '{uri}': only files beside the .gltf are read"
                        )));
                    }
                    let p = dir.unwrap_or(Path::new(".")).join(name);
                    std::fs::read(&p).map_err(|source| MeshError::Io {
                        path: p.display().to_string(),
                        source,
                    })?
                }
            }
        };
        if data.len() < b.length() {
            return Err(MeshError::Invalid(format!(
                "glTF buffer {} holds {} bytes; the file says {}",
                b.index(),
                data.len(),
                b.length()
            )));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// Adds the triangles of `mesh`, placed by `m`, to `parts`.
fn add_mesh(parts: &mut Parts, buffers: &[Vec<u8>], mesh: gltf::Mesh<'_>, m: DMat4) -> Result<()> {
    for p in mesh.primitives() {
        if p.mode() != gltf::mesh::Mode::Triangles {
            continue;
        }
        let r = p.reader(|b| buffers.get(b.index()).map(|d| d.as_slice()));
        let pos: Vec<[f32; 3]> = r
            .read_positions()
            .ok_or_else(|| MeshError::Invalid("a glTF primitive without positions".into()))?
            .collect();
        let n = pos.len();
        let norm: Option<Vec<[f32; 3]>> = r.read_normals().map(|i| i.collect());
        let tan: Option<Vec<[f32; 4]>> = r.read_tangents().map(|i| i.collect());
        let uv: Option<Vec<[f32; 2]>> = r.read_tex_coords(0).map(|i| i.into_f32().collect());
        let idx: Vec<u32> = match r.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..n as u32).collect(),
        };
        parts.push(
            &pos,
            norm.as_deref(),
            tan.as_deref(),
            uv.as_deref(),
            &idx,
            m,
        )?;
    }
    Ok(())
}

/// An OBJ file's faces (triangulated), positions, normals and UVs;
/// materials are not read.
pub fn from_obj_bytes(bytes: &[u8]) -> Result<Mesh> {
    // tobj multiplies face indices without checking for overflow (found by
    // fuzzing): a panic in it is an error about the file.
    std::panic::catch_unwind(|| obj_import(bytes)).unwrap_or_else(|_| {
        Err(MeshError::Obj(
            "the OBJ reader failed on this file (a face index out of range)".into(),
        ))
    })
}

fn obj_import(bytes: &[u8]) -> Result<Mesh> {
    let mut reader = std::io::BufReader::new(bytes);
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _) =
        tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed))
            .map_err(|e| MeshError::Obj(e.to_string()))?;
    let mut parts = Parts::default();
    for m in models {
        let mesh = &m.mesh;
        let pos: Vec<[f32; 3]> = mesh
            .positions
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let norm: Vec<[f32; 3]> = mesh
            .normals
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let uv: Vec<[f32; 2]> = mesh
            .texcoords
            .chunks_exact(2)
            .map(|c| [c[0], c[1]])
            .collect();
        parts.push(
            &pos,
            (norm.len() == pos.len()).then_some(norm.as_slice()),
            None,
            (uv.len() == pos.len()).then_some(uv.as_slice()),
            &mesh.indices,
            DMat4::IDENTITY,
        )?;
    }
    parts.finish()
}

/// Primitives gathered in world space before the frame is completed.
#[derive(Default)]
struct Parts {
    p: Vec<DVec3>,
    n: Vec<Option<DVec3>>,
    t: Vec<Option<[f64; 4]>>,
    uv: Vec<DVec2>,
    idx: Vec<u32>,
}

impl Parts {
    fn push(
        &mut self,
        pos: &[[f32; 3]],
        norm: Option<&[[f32; 3]]>,
        tan: Option<&[[f32; 4]]>,
        uv: Option<&[[f32; 2]]>,
        idx: &[u32],
        m: DMat4,
    ) -> Result<()> {
        let n = pos.len();
        if self.p.len() + n > MAX_VERTICES || (self.idx.len() + idx.len()) / 3 > MAX_TRIANGLES {
            return Err(MeshError::Invalid(format!(
                "over {MAX_VERTICES} vertices or {MAX_TRIANGLES} triangles: too large to preview"
            )));
        }
        if !idx.len().is_multiple_of(3) {
            return Err(MeshError::Invalid(format!(
                "{} indices is not a whole number of triangles",
                idx.len()
            )));
        }
        if let Some(bad) = idx.iter().find(|&&i| i as usize >= n) {
            return Err(MeshError::Invalid(format!(
                "index {bad} past the {n} vertices of its primitive"
            )));
        }
        let base = self.p.len() as u32;
        let normal_m = glam::DMat3::from_mat4(m).inverse().transpose();
        for (i, q) in pos.iter().enumerate() {
            let q = m.transform_point3(DVec3::new(q[0] as f64, q[1] as f64, q[2] as f64));
            if !q.is_finite() {
                return Err(MeshError::Invalid(format!("vertex {i} is not finite")));
            }
            self.p.push(q);
            self.n.push(norm.and_then(|a| a.get(i)).and_then(|v| {
                let v = normal_m * DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
                (v.is_finite() && v.length() > 1e-12).then(|| v.normalize())
            }));
            self.t.push(tan.and_then(|a| a.get(i)).and_then(|v| {
                let d =
                    glam::DMat3::from_mat4(m) * DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
                (d.is_finite() && d.length() > 1e-12)
                    .then(|| [d.x, d.y, d.z, if v[3] < 0.0 { -1.0 } else { 1.0 }])
            }));
            self.uv
                .push(uv.and_then(|a| a.get(i)).map_or(DVec2::ZERO, |v| {
                    let w = DVec2::new(v[0] as f64, v[1] as f64);
                    if w.is_finite() {
                        w
                    } else {
                        DVec2::ZERO
                    }
                }));
        }
        self.idx.extend(idx.iter().map(|i| base + i));
        Ok(())
    }

    fn finish(mut self) -> Result<Mesh> {
        if self.idx.is_empty() {
            return Err(MeshError::Invalid("the file holds no triangles".into()));
        }
        // Face normals and UV tangents, area-weighted, for vertices without.
        let mut face_n = vec![DVec3::ZERO; self.p.len()];
        let mut face_t = vec![DVec3::ZERO; self.p.len()];
        for tri in self.idx.chunks_exact(3) {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| i as usize);
            let (e1, e2) = (self.p[b] - self.p[a], self.p[c] - self.p[a]);
            let n = e1.cross(e2);
            let (d1, d2) = (self.uv[b] - self.uv[a], self.uv[c] - self.uv[a]);
            let det = d1.x * d2.y - d2.x * d1.y;
            let t = if det.abs() > 1e-20 {
                (e1 * d2.y - e2 * d1.y) / det
            } else {
                DVec3::ZERO
            };
            for v in [a, b, c] {
                face_n[v] += n;
                face_t[v] += t * n.length();
            }
        }
        let lo = self
            .p
            .iter()
            .fold(DVec3::splat(f64::INFINITY), |a, b| a.min(*b));
        let hi = self
            .p
            .iter()
            .fold(DVec3::splat(f64::NEG_INFINITY), |a, b| a.max(*b));
        let centre = (lo + hi) * 0.5;
        let half = ((hi - lo) * 0.5).max_element();
        let scale = if half > 0.0 { 1.0 / half } else { 1.0 };
        let vertices = (0..self.p.len())
            .map(|i| {
                let n = self.n[i].unwrap_or_else(|| face_n[i].normalize_or(DVec3::Y));
                let (t, w) = match self.t[i].take() {
                    Some(t) => (DVec3::new(t[0], t[1], t[2]), t[3]),
                    None => (face_t[i], 1.0),
                };
                let t = (t - n * n.dot(t)).normalize_or(n.any_orthonormal_vector());
                let p = (self.p[i] - centre) * scale;
                Vertex {
                    position: p.as_vec3().to_array(),
                    normal: n.as_vec3().to_array(),
                    tangent: [t.x as f32, t.y as f32, t.z as f32, w as f32],
                    uv: [self.uv[i].x as f32, self.uv[i].y as f32],
                }
            })
            .collect();
        Ok(Mesh {
            vertices,
            indices: self.idx,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TETRA: &str = "v 0 0 0\nv 2 0 0\nv 0 2 0\nv 0 0 2\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

    #[test]
    fn an_obj_loads_centred_with_normals_made_from_its_faces() {
        let m = from_obj_bytes(TETRA.as_bytes()).unwrap();
        assert_eq!(m.indices.len(), 12);
        let (lo, hi) = m
            .vertices
            .iter()
            .fold(([f32::MAX; 3], [f32::MIN; 3]), |(l, h), v| {
                (
                    [0, 1, 2].map(|i| l[i].min(v.position[i])),
                    [0, 1, 2].map(|i| h[i].max(v.position[i])),
                )
            });
        assert_eq!(lo, [-1.0; 3]);
        assert_eq!(hi, [1.0; 3]);
        for v in &m.vertices {
            assert!((glam::Vec3::from(v.normal).length() - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn a_glb_with_a_data_uri_loads_and_broken_ones_are_refused() {
        // One triangle: 3 positions (36 bytes) in a base64 data URI.
        let mut bin = Vec::new();
        for v in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
            for c in v {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
        let b64 = {
            const T: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
            let mut s = String::new();
            for c in bin.chunks(3) {
                let n = (c[0] as u32) << 16
                    | (*c.get(1).unwrap_or(&0) as u32) << 8
                    | *c.get(2).unwrap_or(&0) as u32;
                for k in 0..=c.len() {
                    s.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
                }
            }
            s
        };
        let doc = |count: u32| {
            format!(
                r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{b64}"}}],
"bufferViews":[{{"buffer":0,"byteLength":36}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{count},"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],"nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}],"scene":0}}"#
            )
        };
        let m = from_gltf_bytes(doc(3).as_bytes(), None).unwrap();
        assert_eq!(m.indices, vec![0, 1, 2]);
        // A count past the buffer, truncated JSON, garbage: errors, no panic.
        assert!(from_gltf_bytes(doc(1000).as_bytes(), None).is_err());
        assert!(from_gltf_bytes(&doc(3).as_bytes()[..100], None).is_err());
        assert!(from_gltf_bytes(b"glTF\x02\x00\x00\x00garbage", None).is_err());
        assert!(from_obj_bytes(b"v 0 0 0\nf 1 2 3\n").is_err());
        assert!(from_obj_bytes(b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").is_err());
    }

    #[test]
    fn the_fuzzers_obj_face_index_overflow_is_an_error_or_a_mesh() {
        // mesh_obj's crash input: a texture index of -111 that tobj turns
        // into a huge usize and multiplies (a panic with overflow checks).
        let input = b"v\0\0v 1 -1 1\nv 1 1 1\nv -1 1 1\nvt 0 0 -1\n f 1/-111/";
        if let Ok(m) = from_obj_bytes(input) {
            let n = m.vertices.len();
            assert!(m.indices.iter().all(|&i| (i as usize) < n));
        }
    }

    #[test]
    fn mutated_files_end_in_errors_or_usable_meshes_never_panics() {
        // The fuzz targets (fuzz/fuzz_targets/mesh_*.rs) go further; this
        // runs in every test pass: 3000 mutants of a glTF and an OBJ.
        let gltf = r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],"bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0,"children":[]}],"scenes":[{"nodes":[0]}],"scene":0}"#;
        assert!(from_gltf_bytes(gltf.as_bytes(), None).is_ok());
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for (base, is_gltf) in [(gltf.as_bytes(), true), (TETRA.as_bytes(), false)] {
            for _ in 0..1500 {
                let mut b = base.to_vec();
                match next() % 3 {
                    0 => b.truncate((next() % b.len() as u64) as usize),
                    1 => {
                        for _ in 0..1 + next() % 4 {
                            let i = (next() % b.len() as u64) as usize;
                            b[i] = next() as u8;
                        }
                    }
                    _ => {
                        let i = (next() % b.len() as u64) as usize;
                        let digits = b"0123456789-.e";
                        b[i] = digits[(next() % digits.len() as u64) as usize];
                    }
                }
                let r = if is_gltf {
                    from_gltf_bytes(&b, None)
                } else {
                    from_obj_bytes(&b)
                };
                if let Ok(m) = r {
                    let n = m.vertices.len();
                    assert!(m.indices.iter().all(|&i| (i as usize) < n));
                    assert!(m
                        .vertices
                        .iter()
                        .all(|v| v.position.iter().all(|c| c.is_finite())));
                }
            }
        }
    }
}
