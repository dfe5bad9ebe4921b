//! The OBJ/MTL loader.
//!
//! Parsing is done by `tobj`, but `tobj` reports errors without line numbers and panics on
//! some malformed MTL lines (a colour with fewer than three numbers). So the OBJ text and
//! every MTL library are first checked here, line by line, and rewritten into a plain form
//! that `tobj` cannot fail on:
//!
//! * every line keeps its number (dropped statements become empty lines);
//! * `#` comments are removed;
//! * `v` lines keep x y z (and w), vertex colours are dropped;
//! * `vt` lines always have u and v;
//! * face indices are made absolute (negative, relative indices are resolved), and a face
//!   keeps texture coordinates (normals) only if all of its vertices have them;
//! * `l` and `p` elements are dropped (they have no area);
//! * each `mtllib` line is replaced by the index of its already checked libraries;
//! * MTL files keep only `newmtl`, `Ka`, `Kd`, `Ks`, `Ke`, `Ni` and `illum`, with a
//!   one-number colour written out as three equal numbers.

use std::collections::HashSet;
use std::fmt::Write as _;
use std::path::Path;

use glam::Vec3;

use super::{Material, MemoryFiles, ObjModel, SceneError, SceneTriangle};
use crate::error::decode_text;

/// Loads an OBJ model and the MTL libraries it names (relative to the OBJ's directory).
///
/// Faces are triangulated as fans; faces with no area are skipped and counted. A triangle's
/// material is its index in the MTL order across all libraries; faces before any `usemtl`,
/// or with a material no library defines, get `materials.len()` (the default grey that is
/// appended later).
pub fn load_obj(path: &Path) -> Result<ObjModel, SceneError> {
    load_obj_in(path, &MemoryFiles::default())
}

/// [`load_obj`], reading the OBJ and its libraries from `files` where they are there.
pub(super) fn load_obj_in(path: &Path, files: &MemoryFiles) -> Result<ObjModel, SceneError> {
    let text = files.read_text(path)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let prepared = prepare_obj(&text, path, dir, files)?;
    let mut warnings = prepared.warnings;

    // tobj's optional features add fields; the struct update keeps this building with them.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let libraries = &prepared.libraries;
    let (models, materials) = tobj::load_obj_buf(&mut prepared.text.as_bytes(), &options, |name: &Path| {
        name.to_str()
            .and_then(|s| s.parse::<usize>().ok())
            .and_then(|k| libraries.get(k).cloned())
            .unwrap_or(Err(tobj::LoadError::OpenFileFailed))
    })
    .map_err(|e| SceneError::new(path, None, format!("the OBJ parser failed: {e}")))?;
    let materials = materials.map_err(|e| SceneError::new(path, None, format!("the MTL parser failed: {e}")))?;
    let materials: Vec<Material> = materials.into_iter().map(convert_material).collect();
    let default_id = materials.len();

    let mut triangles = Vec::new();
    let mut degenerate = 0;
    for model in &models {
        let mesh = &model.mesh;
        let material = mesh.material_id.filter(|&id| id < default_id).unwrap_or(default_id) as u32;
        let vertex_count = mesh.positions.len() / 3;
        let has_uv = !mesh.texcoords.is_empty() && mesh.texcoords.len() / 2 == vertex_count;
        let has_n = !mesh.normals.is_empty() && mesh.normals.len() / 3 == vertex_count;
        if !mesh.texcoords.is_empty() && !has_uv {
            warnings.push(format!(
                "{}: object `{}`: only some faces have texture coordinates; ignoring them",
                path.display(),
                model.name
            ));
        }
        if !mesh.normals.is_empty() && !has_n {
            warnings.push(format!(
                "{}: object `{}`: only some faces have vertex normals; ignoring them",
                path.display(),
                model.name
            ));
        }
        let internal = || SceneError::new(path, None, "internal error: the OBJ parser returned a bad index");
        let get3 = |data: &[f32], i: u32| -> Option<Vec3> {
            let i = i as usize * 3;
            Some(Vec3::new(*data.get(i)?, *data.get(i + 1)?, *data.get(i + 2)?))
        };
        let get_uv = |i: u32| -> Option<Vec3> {
            let i = i as usize * 2;
            Some(Vec3::new(*mesh.texcoords.get(i)?, *mesh.texcoords.get(i + 1)?, 0.0))
        };
        for face in mesh.indices.chunks_exact(3) {
            let mut p = [Vec3::ZERO; 3];
            let mut n = [Vec3::ZERO; 3];
            let mut uv = [Vec3::ZERO; 3];
            for k in 0..3 {
                p[k] = get3(&mesh.positions, face[k]).ok_or_else(internal)?;
                if has_n {
                    n[k] = get3(&mesh.normals, face[k]).ok_or_else(internal)?;
                }
                if has_uv {
                    uv[k] = get_uv(face[k]).ok_or_else(internal)?;
                }
            }
            let area2 = (p[1] - p[0]).cross(p[2] - p[0]).length();
            if !(area2 > 0.0 && area2.is_finite()) {
                degenerate += 1;
                continue;
            }
            triangles.push(SceneTriangle { p, n: has_n.then_some(n), uv: has_uv.then_some(uv), material });
        }
    }

    if degenerate > 0 {
        warnings.push(format!(
            "{}: skipped {degenerate} degenerate triangle{} (zero area)",
            path.display(),
            if degenerate == 1 { "" } else { "s" }
        ));
    }
    if triangles.is_empty() {
        let detail = match degenerate {
            0 => String::new(),
            1 => " (its only triangle is degenerate)".to_string(),
            n => format!(" (all {n} are degenerate)"),
        };
        return Err(SceneError::new(path, None, format!("the model has no triangles{detail}")));
    }

    Ok(ObjModel { triangles, materials, degenerate_triangles: degenerate, warnings })
}

fn convert_material(m: tobj::Material) -> Material {
    let v = |c: Option<[f32; 3]>| c.map_or(Vec3::ZERO, Vec3::from_array);
    Material {
        name: m.name,
        illum: m.illumination_model.map_or(0, i32::from),
        ka: v(m.ambient),
        kd: v(m.diffuse),
        ks: v(m.specular),
        emission: v(m.emissive),
        ni: m.optical_density.unwrap_or(1.0),
    }
}

/// The OBJ text rewritten for `tobj`, with the checked MTL libraries it refers to.
struct PreparedObj {
    text: String,
    /// One entry per `mtllib` line, in file order (all files of the line merged).
    libraries: Vec<tobj::MTLLoadResult>,
    warnings: Vec<String>,
}

/// The part of a line before a `#` comment.
fn strip_comment(line: &str) -> &str {
    match line.find('#') {
        Some(i) => &line[..i],
        None => line,
    }
}

/// The text of a statement after its keyword, trimmed (keeps inner spaces of names).
fn rest_after_keyword<'a>(line: &'a str, keyword: &str) -> &'a str {
    line.trim_start().get(keyword.len()..).unwrap_or("").trim()
}

/// Parses every token as an `f32`, naming the first one that is not a number.
fn parse_floats(tokens: &[&str], path: &Path, line: usize, what: &str) -> Result<Vec<f32>, SceneError> {
    tokens
        .iter()
        .map(|t| {
            t.parse::<f32>().map_err(|_| SceneError::new(path, Some(line), format!("{what}: `{t}` is not a number")))
        })
        .collect()
}

/// Errors unless every value is finite.
fn check_finite(values: &[f32], tokens: &[&str], path: &Path, line: usize, what: &str) -> Result<(), SceneError> {
    match values.iter().zip(tokens).find(|(v, _)| !v.is_finite()) {
        Some((_, t)) => Err(SceneError::new(path, Some(line), format!("{what}: non-finite coordinate `{t}`"))),
        None => Ok(()),
    }
}

fn prepare_obj(text: &str, path: &Path, dir: &Path, files: &MemoryFiles) -> Result<PreparedObj, SceneError> {
    let mut out = String::with_capacity(text.len());
    let mut libraries = Vec::new();
    let mut warnings = Vec::new();
    let mut known_materials: HashSet<String> = HashSet::new();
    let mut warned_materials: HashSet<String> = HashSet::new();
    let (mut positions, mut texcoords, mut normals) = (0usize, 0usize, 0usize);
    let mut ignored_elements = 0usize;

    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = strip_comment(raw);
        let tokens: Vec<&str> = line.split_whitespace().collect();
        let Some((&keyword, args)) = tokens.split_first() else {
            out.push('\n');
            continue;
        };
        let err = |msg: String| SceneError::new(path, Some(line_no), msg);
        match keyword {
            "v" => {
                let what = "vertex (v)";
                let values = parse_floats(args, path, line_no, what)?;
                if !matches!(values.len(), 3 | 4 | 6) {
                    return Err(err(format!(
                        "{what} needs 3 numbers (x y z, optionally followed by w or an RGB \
                         colour), found {}",
                        values.len()
                    )));
                }
                let kept = if values.len() == 4 { 4 } else { 3 };
                check_finite(&values[..kept], &args[..kept], path, line_no, what)?;
                if kept == 4 {
                    let w = values[3];
                    if w == 0.0 {
                        return Err(err(format!("{what}: the weight w is 0")));
                    }
                    if values[..3].iter().any(|c| !(c / w).is_finite()) {
                        return Err(err(format!("{what}: non-finite coordinate after dividing by w = {}", args[3])));
                    }
                }
                positions += 1;
                let _ = writeln!(out, "v {}", args[..kept].join(" "));
            }
            "vt" => {
                let what = "texture coordinate (vt)";
                let values = parse_floats(args, path, line_no, what)?;
                if !(1..=3).contains(&values.len()) {
                    return Err(err(format!("{what} needs 1 to 3 numbers (u [v [w]]), found {}", values.len())));
                }
                check_finite(&values, args, path, line_no, what)?;
                texcoords += 1;
                let _ = writeln!(out, "vt {} {}", args[0], args.get(1).unwrap_or(&"0"));
            }
            "vn" => {
                let what = "normal (vn)";
                let values = parse_floats(args, path, line_no, what)?;
                if values.len() != 3 {
                    return Err(err(format!("{what} needs 3 numbers, found {}", values.len())));
                }
                check_finite(&values, args, path, line_no, what)?;
                normals += 1;
                let _ = writeln!(out, "vn {}", args.join(" "));
            }
            "f" => {
                if args.len() < 3 {
                    return Err(err(format!("a face (f) needs at least 3 vertices, found {}", args.len())));
                }
                let counts = [positions, texcoords, normals];
                let mut refs = Vec::with_capacity(args.len());
                for token in args {
                    refs.push(parse_face_vertex(token, counts).map_err(err)?);
                }
                let all_vt = refs.iter().all(|r| r[1].is_some());
                let all_vn = refs.iter().all(|r| r[2].is_some());
                out.push('f');
                for r in &refs {
                    let _ = write!(out, " {}", r[0].unwrap_or(0));
                    match (all_vt, all_vn) {
                        (true, true) => {
                            let _ = write!(out, "/{}/{}", r[1].unwrap_or(0), r[2].unwrap_or(0));
                        }
                        (true, false) => {
                            let _ = write!(out, "/{}", r[1].unwrap_or(0));
                        }
                        (false, true) => {
                            let _ = write!(out, "//{}", r[2].unwrap_or(0));
                        }
                        (false, false) => {}
                    }
                }
                out.push('\n');
            }
            "l" | "p" => {
                ignored_elements += 1;
                out.push('\n');
            }
            "o" | "g" => {
                let _ = writeln!(out, "{keyword} {}", rest_after_keyword(line, keyword));
            }
            "mtllib" => {
                let rest = rest_after_keyword(line, keyword);
                if rest.is_empty() {
                    return Err(err("mtllib without a file name".to_string()));
                }
                // A single name may contain spaces; otherwise the names are separated by
                // whitespace.
                let names: Vec<&str> =
                    if files.is_file(&dir.join(rest)) { vec![rest] } else { rest.split_whitespace().collect() };
                let mut combined = String::new();
                for name in names {
                    let mtl_path = dir.join(name);
                    let bytes = files
                        .read(&mtl_path)
                        .map_err(|e| err(format!("cannot read material library {}: {e}", mtl_path.display())))?;
                    let mtl_text = decode_text(bytes, &mtl_path)?;
                    let (normalised, names) = prepare_mtl(&mtl_text, &mtl_path)?;
                    known_materials.extend(names);
                    combined.push_str(&normalised);
                }
                let result = tobj::load_mtl_buf(&mut combined.as_bytes());
                if let Err(e) = &result {
                    return Err(err(format!("the MTL parser failed: {e}")));
                }
                let _ = writeln!(out, "mtllib {}", libraries.len());
                libraries.push(result);
            }
            "usemtl" => {
                let name = rest_after_keyword(line, keyword);
                if name.is_empty() {
                    return Err(err("usemtl without a material name".to_string()));
                }
                if !known_materials.contains(name) && warned_materials.insert(name.to_string()) {
                    warnings.push(format!(
                        "{}:{line_no}: material `{name}` is not defined by any material \
                         library loaded before this line; using the default grey",
                        path.display()
                    ));
                }
                let _ = writeln!(out, "usemtl {name}");
            }
            _ => out.push('\n'),
        }
    }

    if ignored_elements > 0 {
        warnings.push(format!(
            "{}: ignored {ignored_elements} line/point element{} (l, p): they have no area",
            path.display(),
            if ignored_elements == 1 { "" } else { "s" }
        ));
    }
    Ok(PreparedObj { text: out, libraries, warnings })
}

/// Parses one `v`, `v/vt`, `v//vn` or `v/vt/vn` reference of a face, given how many
/// positions, texture coordinates and normals are defined so far. Returns absolute 1-based
/// indices.
fn parse_face_vertex(token: &str, counts: [usize; 3]) -> Result<[Option<usize>; 3], String> {
    const KINDS: [(&str, &str); 3] =
        [("vertex", "vertices (v)"), ("texture coordinate", "texture coordinates (vt)"), ("normal", "normals (vn)")];
    let parts: Vec<&str> = token.split('/').collect();
    if parts.len() > 3 {
        return Err(format!("face vertex `{token}` has more than 3 parts (v/vt/vn)"));
    }
    let mut out = [None; 3];
    for (k, part) in parts.iter().enumerate() {
        let (kind, plural) = KINDS[k];
        if part.is_empty() {
            if k == 0 {
                return Err(format!("face vertex `{token}` has no vertex index"));
            }
            continue;
        }
        let index: i64 =
            part.parse().map_err(|_| format!("face vertex `{token}`: {kind} index `{part}` is not an integer"))?;
        let count = counts[k];
        let absolute = if index == 0 {
            return Err(format!("face vertex `{token}`: {kind} index 0 is invalid (OBJ indices start at 1)"));
        } else if index > 0 {
            usize::try_from(index).ok().filter(|&i| i <= count)
        } else {
            usize::try_from(index.unsigned_abs()).ok().filter(|&back| back <= count).map(|back| count - back + 1)
        };
        match absolute {
            Some(i) => out[k] = Some(i),
            None => {
                return Err(format!(
                    "face vertex `{token}`: {kind} index {index} is out of range \
                     ({count} {plural} defined before this line)"
                ));
            }
        }
    }
    Ok(out)
}

/// Checks an MTL file and rewrites it into a form `tobj` parses without error. Returns the
/// rewritten text and the names of its materials.
fn prepare_mtl(text: &str, path: &Path) -> Result<(String, Vec<String>), SceneError> {
    let mut out = String::with_capacity(text.len());
    let mut names = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = strip_comment(raw);
        let tokens: Vec<&str> = line.split_whitespace().collect();
        let Some((&keyword, args)) = tokens.split_first() else {
            out.push('\n');
            continue;
        };
        let err = |msg: String| SceneError::new(path, Some(line_no), msg);
        let in_material = !names.is_empty();
        let needs_material = || {
            if in_material { Ok(()) } else { Err(err(format!("{keyword} before any newmtl"))) }
        };
        match keyword {
            "newmtl" => {
                let name = rest_after_keyword(line, keyword);
                if name.is_empty() {
                    return Err(err("newmtl without a material name".to_string()));
                }
                let _ = writeln!(out, "newmtl {name}");
                names.push(name.to_string());
            }
            "Ka" | "Kd" | "Ks" | "Ke" => {
                needs_material()?;
                if let Some(form) = args.first().filter(|a| matches!(**a, "spectral" | "xyz")) {
                    return Err(err(format!("{keyword} {form} colours are not supported")));
                }
                let values = parse_floats(args, path, line_no, keyword)?;
                let (r, g, b) = match args {
                    [grey] => (grey, grey, grey),
                    [r, g, b] => (r, g, b),
                    _ => {
                        return Err(err(format!(
                            "{keyword} needs 1 number (grey) or 3 numbers (r g b), found {}",
                            values.len()
                        )));
                    }
                };
                if let Some((_, t)) = values.iter().zip(args).find(|(v, _)| !v.is_finite()) {
                    return Err(err(format!("{keyword}: non-finite value `{t}`")));
                }
                let _ = writeln!(out, "{keyword} {r} {g} {b}");
            }
            "Ni" => {
                needs_material()?;
                let values = parse_floats(args, path, line_no, keyword)?;
                match values.as_slice() {
                    [v] if v.is_finite() => {}
                    [_] => return Err(err(format!("Ni: non-finite value `{}`", args[0]))),
                    _ => {
                        return Err(err(format!(
                            "Ni needs 1 number (the index of refraction), found {}",
                            values.len()
                        )));
                    }
                }
                let _ = writeln!(out, "Ni {}", args[0]);
            }
            "illum" => {
                needs_material()?;
                let value = match args {
                    [v] => v.parse::<u8>().ok().filter(|v| *v <= 10),
                    _ => None,
                };
                match value {
                    Some(v) => {
                        let _ = writeln!(out, "illum {v}");
                    }
                    None => {
                        return Err(err(format!("illum needs one integer from 0 to 10, found `{}`", args.join(" "))));
                    }
                }
            }
            // Everything else (textures, Ns, d, ...) is not used by the simulator.
            _ => out.push('\n'),
        }
    }
    Ok((out, names))
}
