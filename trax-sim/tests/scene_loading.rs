//! The scene loader on good and bad input: every bad input gives an error that names the
//! file and the line and says what is wrong.

use std::fs;
use std::path::{Path, PathBuf};

use glam::Vec3;
use trax_sim::scene::{
    MemoryFiles, ObjModel, SceneError, ScenePaths, load_obj, load_scene, load_scene_with, parse_light, parse_view,
    read_light_file, read_view_file,
};

/// A directory of fixture files, unique to one test, removed when the test ends.
struct Fixture {
    dir: PathBuf,
}

impl Fixture {
    fn new(test: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("trax-scene-loading-{}", std::process::id())).join(test);
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("create fixture directory");
        Fixture { dir }
    }

    fn file(&self, name: &str, contents: &str) -> PathBuf {
        let path = self.dir.join(name);
        fs::write(&path, contents).expect("write fixture file");
        path
    }

    /// Writes `model.obj` and loads it.
    fn load(&self, obj: &str) -> Result<ObjModel, SceneError> {
        load_obj(&self.file("model.obj", obj))
    }
}

impl Drop for Fixture {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.dir);
    }
}

/// Asserts that `err` names `path` and `line`, that its message contains every one of
/// `needles`, and that its display has the `file:line: message` form.
#[track_caller]
fn assert_error(err: &SceneError, path: &Path, line: Option<usize>, needles: &[&str]) {
    assert_eq!(err.path, path, "wrong file in {err}");
    assert_eq!(err.line, line, "wrong line in {err}");
    for needle in needles {
        assert!(err.message.contains(needle), "`{err}` does not mention `{needle}`");
    }
    let prefix = match line {
        Some(line) => format!("{}:{line}: ", path.display()),
        None => format!("{}: ", path.display()),
    };
    assert!(err.to_string().starts_with(&prefix), "`{err}` does not start with `{prefix}`");
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

// ---------------------------------------------------------------------------------------
// OBJ geometry errors

#[test]
fn missing_obj_file() {
    let fx = Fixture::new("missing_obj_file");
    let path = fx.dir.join("nothing-here.obj");
    let err = load_obj(&path).unwrap_err();
    // the path is in the error's prefix (checked by assert_error), not repeated in the message
    assert_error(&err, &path, None, &["cannot read the file", "No such file or directory"]);
    assert!(!err.message.contains("nothing-here"), "{err}");
}

#[test]
fn vertex_with_two_numbers() {
    let fx = Fixture::new("vertex_with_two_numbers");
    let err = fx.load("# a comment\nv 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n").unwrap_err();
    assert_error(&err, &fx.dir.join("model.obj"), Some(3), &["vertex (v)", "needs 3 numbers"]);
}

#[test]
fn vertex_with_a_word() {
    let fx = Fixture::new("vertex_with_a_word");
    let err = fx.load("v 0 0 0\nv 1 zero 0\n").unwrap_err();
    assert_error(&err, &fx.dir.join("model.obj"), Some(2), &["`zero` is not a number"]);
}

#[test]
fn nan_coordinate() {
    let fx = Fixture::new("nan_coordinate");
    let err = fx.load("v 0 0 0\nv 1 0 0\nv NaN 1 0\nf 1 2 3\n").unwrap_err();
    assert_error(&err, &fx.dir.join("model.obj"), Some(3), &["non-finite coordinate", "NaN"]);
}

#[test]
fn infinite_coordinate() {
    let fx = Fixture::new("infinite_coordinate");
    let err = fx.load("v 0 0 0\nv 1 0 inf\nv 0 1 0\nf 1 2 3\n").unwrap_err();
    assert_error(&err, &fx.dir.join("model.obj"), Some(2), &["non-finite coordinate", "inf"]);
    // A number too large for f32 is infinite too.
    let err = fx.load("v 0 0 0\nv 1 0 0\nv 0 1e39 0\nf 1 2 3\n").unwrap_err();
    assert_error(&err, &fx.dir.join("model.obj"), Some(3), &["non-finite coordinate"]);
}

#[test]
fn malformed_texcoord_and_normal() {
    let fx = Fixture::new("malformed_texcoord_and_normal");
    let obj = fx.dir.join("model.obj");
    let err = fx.load("vt 0.5 x\n").unwrap_err();
    assert_error(&err, &obj, Some(1), &["texture coordinate (vt)", "`x` is not a number"]);
    let err = fx.load("vt\n").unwrap_err();
    assert_error(&err, &obj, Some(1), &["texture coordinate (vt)", "found 0"]);
    let err = fx.load("vn 0 1\n").unwrap_err();
    assert_error(&err, &obj, Some(1), &["normal (vn)", "needs 3 numbers, found 2"]);
    let err = fx.load("v 0 0 0\nvn 0 inf 0\n").unwrap_err();
    assert_error(&err, &obj, Some(2), &["normal (vn)", "non-finite"]);
}

#[test]
fn face_index_zero() {
    let fx = Fixture::new("face_index_zero");
    let err = fx.load(&format!("{TRIANGLE}f 0 1 2\n")).unwrap_err();
    assert_error(&err, &fx.dir.join("model.obj"), Some(4), &["index 0", "start at 1"]);
}

#[test]
fn face_index_out_of_range() {
    let fx = Fixture::new("face_index_out_of_range");
    let obj = fx.dir.join("model.obj");
    let err = fx.load(&format!("{TRIANGLE}f 1 2 4\n")).unwrap_err();
    assert_error(&err, &obj, Some(4), &["vertex index 4 is out of range", "3 vertices"]);
    let err = fx.load(&format!("{TRIANGLE}f 1 2 -4\n")).unwrap_err();
    assert_error(&err, &obj, Some(4), &["vertex index -4 is out of range"]);
    // A vertex defined after the face does not count.
    let err = fx.load(&format!("{TRIANGLE}f 1 2 3 4\nv 1 1 0\n")).unwrap_err();
    assert_error(&err, &obj, Some(4), &["vertex index 4 is out of range"]);
    // Texture coordinate and normal indices are checked too.
    let err = fx.load(&format!("{TRIANGLE}vt 0 0\nf 1/1 2/2 3/1\n")).unwrap_err();
    assert_error(&err, &obj, Some(5), &["texture coordinate index 2 is out of range"]);
    let err = fx.load(&format!("{TRIANGLE}f 1//1 2//1 3//1\n")).unwrap_err();
    assert_error(&err, &obj, Some(4), &["normal index 1 is out of range", "0 normals"]);
    // Indices too large for any integer type are out of range, not a crash.
    let err = fx.load(&format!("{TRIANGLE}f 1 2 9223372036854775807\n")).unwrap_err();
    assert_error(&err, &obj, Some(4), &["out of range"]);
    let err = fx.load(&format!("{TRIANGLE}f 1 2 -9223372036854775808\n")).unwrap_err();
    assert_error(&err, &obj, Some(4), &["out of range"]);
}

#[test]
fn face_index_not_an_integer() {
    let fx = Fixture::new("face_index_not_an_integer");
    let obj = fx.dir.join("model.obj");
    let err = fx.load(&format!("{TRIANGLE}f 1 2.0 3\n")).unwrap_err();
    assert_error(&err, &obj, Some(4), &["`2.0` is not an integer"]);
    let err = fx.load(&format!("{TRIANGLE}f 1 2 three\n")).unwrap_err();
    assert_error(&err, &obj, Some(4), &["`three` is not an integer"]);
    let err = fx.load(&format!("{TRIANGLE}f 1 2 /3\n")).unwrap_err();
    assert_error(&err, &obj, Some(4), &["no vertex index"]);
    let err = fx.load(&format!("{TRIANGLE}f 1 2 3/1/1/1\n")).unwrap_err();
    assert_error(&err, &obj, Some(4), &["more than 3 parts"]);
}

#[test]
fn face_with_two_vertices() {
    let fx = Fixture::new("face_with_two_vertices");
    let err = fx.load(&format!("{TRIANGLE}\nf 1 2\n")).unwrap_err();
    assert_error(&err, &fx.dir.join("model.obj"), Some(5), &["face (f) needs at least 3 vertices, found 2"]);
}

#[test]
fn degenerate_triangles_are_skipped_and_counted() {
    let fx = Fixture::new("degenerate_triangles");
    let model = fx
        .load(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\n\
             f 1 2 3\n\
             f 1 2 4\n\
             f 1 1 3\n\
             f 3 2 1\n",
        )
        .unwrap();
    assert_eq!(model.degenerate_triangles, 2);
    assert_eq!(model.triangles.len(), 2);
    assert_eq!(model.triangles[0].p, [Vec3::ZERO, Vec3::X, Vec3::Y]);
    assert_eq!(model.triangles[1].p, [Vec3::Y, Vec3::X, Vec3::ZERO]);
    let summaries: Vec<_> = model.warnings.iter().filter(|w| w.contains("degenerate")).collect();
    assert_eq!(summaries.len(), 1, "{:?}", model.warnings);
    assert!(summaries[0].contains("skipped 2 degenerate triangles"), "{}", summaries[0]);
}

#[test]
fn model_without_faces_is_rejected() {
    let fx = Fixture::new("model_without_faces");
    let obj = fx.dir.join("model.obj");
    let err = fx.load(TRIANGLE).unwrap_err();
    assert_error(&err, &obj, None, &["the model has no triangles"]);
    let err = fx.load("").unwrap_err();
    assert_error(&err, &obj, None, &["the model has no triangles"]);
    // Only degenerate faces: nothing left either.
    let err = fx.load("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").unwrap_err();
    assert_error(&err, &obj, None, &["the model has no triangles", "degenerate"]);
}

// ---------------------------------------------------------------------------------------
// OBJ geometry that loads

#[test]
fn quad_is_split_into_a_fan() {
    let fx = Fixture::new("quad_fan");
    let model = fx.load("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
    let v = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
    let tris: Vec<_> = model.triangles.iter().map(|t| t.p).collect();
    assert_eq!(tris, vec![[v[0], v[1], v[2]], [v[0], v[2], v[3]]]);
    assert_eq!(model.degenerate_triangles, 0);
}

#[test]
fn pentagon_is_split_into_a_fan() {
    let fx = Fixture::new("pentagon_fan");
    let model = fx.load("v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 3 0\nv -1 1 0\nf 1 2 3 4 5\n").unwrap();
    let v = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(3.0, 1.0, 0.0),
        Vec3::new(1.0, 3.0, 0.0),
        Vec3::new(-1.0, 1.0, 0.0),
    ];
    let tris: Vec<_> = model.triangles.iter().map(|t| t.p).collect();
    assert_eq!(tris, vec![[v[0], v[1], v[2]], [v[0], v[2], v[3]], [v[0], v[3], v[4]]]);
}

#[test]
fn negative_indices_are_relative() {
    let fx = Fixture::new("negative_indices");
    let model = fx
        .load(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n\
             v 5 0 0\nv 6 0 0\nv 5 1 0\nf -3 -2 -1\n\
             f 1 -2 -1\n",
        )
        .unwrap();
    let tris: Vec<_> = model.triangles.iter().map(|t| t.p).collect();
    let x5 = Vec3::new(5.0, 0.0, 0.0);
    assert_eq!(
        tris,
        vec![
            [Vec3::ZERO, Vec3::X, Vec3::Y],
            [x5, Vec3::new(6.0, 0.0, 0.0), Vec3::new(5.0, 1.0, 0.0)],
            [Vec3::ZERO, Vec3::new(6.0, 0.0, 0.0), Vec3::new(5.0, 1.0, 0.0)],
        ]
    );
}

#[test]
fn normals_and_texture_coordinates() {
    let fx = Fixture::new("normals_and_texcoords");
    let model = fx
        .load(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\n\
             vt 0 0\nvt 1 0\nvt 0.25\n\
             vn 0 0 1\nvn 0 1 0\n\
             f 1/1/1 2/2/1 3/3/2\n\
             g plain\nf 1 2 3\n",
        )
        .unwrap();
    assert_eq!(model.triangles.len(), 2);
    let t = &model.triangles[0];
    assert_eq!(t.n, Some([Vec3::Z, Vec3::Z, Vec3::Y]));
    assert_eq!(t.uv, Some([Vec3::ZERO, Vec3::X, Vec3::new(0.25, 0.0, 0.0)]));
    assert_eq!(model.triangles[1].n, None);
    assert_eq!(model.triangles[1].uv, None);
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
}

#[test]
fn partial_texture_coordinates_are_dropped() {
    let fx = Fixture::new("partial_texcoords");
    // A face with texture coordinates on only some vertices has none; within one object,
    // faces with and without them cannot be told apart, so all are dropped with a warning.
    let model = fx.load("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3//1\nf 1/1 2/1 3/1\n").unwrap();
    assert_eq!(model.triangles.len(), 2);
    assert!(model.triangles.iter().all(|t| t.uv.is_none()));
    assert_eq!(model.triangles[0].p, [Vec3::ZERO, Vec3::X, Vec3::Y]);
    assert_eq!(model.triangles[1].p, [Vec3::ZERO, Vec3::X, Vec3::Y]);
    assert!(
        model.warnings.iter().any(|w| w.contains("only some faces have texture coordinates")),
        "{:?}",
        model.warnings
    );
}

#[test]
fn comments_w_and_vertex_colours() {
    let fx = Fixture::new("comments_w_colours");
    let model = fx
        .load(
            "v 0 0 0 # origin\n\
             v 2 0 0 2\n\
             v 0 1 0 1 0 0\n\
             s off\n\
             l 1 2\n\
             f 1 2 3 # the only face\n",
        )
        .unwrap();
    assert_eq!(model.triangles.len(), 1);
    assert_eq!(model.triangles[0].p, [Vec3::ZERO, Vec3::X, Vec3::Y]);
    assert!(model.warnings.iter().any(|w| w.contains("ignored 1 line/point element")));
}

// ---------------------------------------------------------------------------------------
// Materials

#[test]
fn missing_mtllib() {
    let fx = Fixture::new("missing_mtllib");
    let err = fx.load(&format!("# header\nmtllib nowhere.mtl\n{TRIANGLE}f 1 2 3\n")).unwrap_err();
    let shown = fx.dir.join("nowhere.mtl").display().to_string();
    assert_error(
        &err,
        &fx.dir.join("model.obj"),
        Some(2),
        &["cannot read material library", &shown, "No such file or directory"],
    );
    let err = fx.load("mtllib\n").unwrap_err();
    assert_error(&err, &fx.dir.join("model.obj"), Some(1), &["mtllib without a file name"]);
}

#[test]
fn kd_with_one_number_is_grey() {
    let fx = Fixture::new("kd_grey");
    fx.file("m.mtl", "newmtl grey\nKd 0.5\nKe 2\n");
    let model = fx.load(&format!("mtllib m.mtl\nusemtl grey\n{TRIANGLE}f 1 2 3\n")).unwrap();
    assert_eq!(model.materials.len(), 1);
    let m = &model.materials[0];
    assert_eq!(m.name, "grey");
    assert_eq!(m.kd, Vec3::splat(0.5));
    assert_eq!(m.emission, Vec3::splat(2.0));
    // Missing values take their defaults.
    assert_eq!((m.ka, m.ks, m.ni, m.illum), (Vec3::ZERO, Vec3::ZERO, 1.0, 0));
    assert_eq!(model.triangles[0].material, 0);
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
}

#[test]
fn kd_with_two_numbers_is_rejected() {
    let fx = Fixture::new("kd_two_numbers");
    let mtl = fx.file("m.mtl", "# materials\nnewmtl a\nKd 0.5 0.5\n");
    let err = fx.load(&format!("mtllib m.mtl\n{TRIANGLE}f 1 2 3\n")).unwrap_err();
    assert_error(&err, &mtl, Some(3), &["Kd needs 1 number (grey) or 3 numbers", "found 2"]);
    // Four numbers are no better.
    fs::write(&mtl, "newmtl a\nKs 1 1 1 1\n").unwrap();
    let err = fx.load(&format!("mtllib m.mtl\n{TRIANGLE}f 1 2 3\n")).unwrap_err();
    assert_error(&err, &mtl, Some(2), &["Ks needs 1 number", "found 4"]);
    // No numbers at all (tobj would panic on this one).
    fs::write(&mtl, "newmtl a\n\nKa\n").unwrap();
    let err = fx.load(&format!("mtllib m.mtl\n{TRIANGLE}f 1 2 3\n")).unwrap_err();
    assert_error(&err, &mtl, Some(3), &["Ka needs 1 number", "found 0"]);
}

#[test]
fn kd_with_a_word_is_rejected() {
    let fx = Fixture::new("kd_word");
    let mtl = fx.file("m.mtl", "newmtl a\nKd abc\n");
    let err = fx.load(&format!("mtllib m.mtl\n{TRIANGLE}f 1 2 3\n")).unwrap_err();
    assert_error(&err, &mtl, Some(2), &["Kd", "`abc` is not a number"]);
    fs::write(&mtl, "newmtl a\nKe 1 nan 1\n").unwrap();
    let err = fx.load(&format!("mtllib m.mtl\n{TRIANGLE}f 1 2 3\n")).unwrap_err();
    assert_error(&err, &mtl, Some(2), &["Ke", "non-finite"]);
}

#[test]
fn other_mtl_errors() {
    let fx = Fixture::new("other_mtl_errors");
    let mtl = fx.dir.join("m.mtl");
    let obj = format!("mtllib m.mtl\n{TRIANGLE}f 1 2 3\n");
    let cases: [(&str, usize, &str); 6] = [
        ("newmtl a\nillum 2.5\n", 2, "illum needs one integer from 0 to 10"),
        ("newmtl a\nillum 300\n", 2, "illum needs one integer"),
        ("newmtl a\nillum\n", 2, "illum needs one integer"),
        ("newmtl a\nNi glass\n", 2, "`glass` is not a number"),
        ("Kd 1 1 1\nnewmtl a\n", 1, "Kd before any newmtl"),
        ("newmtl a\nnewmtl\n", 2, "newmtl without a material name"),
    ];
    for (text, line, needle) in cases {
        fs::write(&mtl, text).unwrap();
        let err = fx.load(&obj).unwrap_err();
        assert_error(&err, &mtl, Some(line), &[needle]);
    }
}

#[test]
fn mtl_values_are_read() {
    let fx = Fixture::new("mtl_values");
    fx.file(
        "m.mtl",
        "newmtl glass # comment\nillum 7\nKa 0.1 0.2 0.3\nKd 0.4 0.5 0.6\nKs 1 1 1\n\
         Ni 1.5\nNs 100\nd 0.5\nmap_Kd texture.png\n",
    );
    let model = fx.load(&format!("mtllib m.mtl\nusemtl glass\n{TRIANGLE}f 1 2 3\n")).unwrap();
    let m = &model.materials[0];
    assert_eq!(m.name, "glass");
    assert_eq!(m.illum, 7);
    assert_eq!(m.ka, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(m.kd, Vec3::new(0.4, 0.5, 0.6));
    assert_eq!(m.ks, Vec3::ONE);
    assert_eq!(m.emission, Vec3::ZERO);
    assert_eq!(m.ni, 1.5);
}

#[test]
fn usemtl_order_and_unknown_materials() {
    let fx = Fixture::new("usemtl_order");
    fx.file("a.mtl", "newmtl red\nKd 1 0 0\nnewmtl green\nKd 0 1 0\n");
    fx.file("b.mtl", "newmtl blue\nKd 0 0 1\n");
    let model = fx
        .load(
            "mtllib a.mtl\nmtllib b.mtl\n\
             v 0 0 0\nv 1 0 0\nv 0 1 0\n\
             f 1 2 3\n\
             usemtl blue\nf 1 2 3\n\
             usemtl red\nf 1 2 3\n\
             usemtl chrome\nf 1 2 3\n\
             usemtl green\nf 1 2 3\n\
             usemtl chrome\nf 1 2 3\n",
        )
        .unwrap();
    let names: Vec<_> = model.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["red", "green", "blue"]);
    assert_eq!(model.materials[2].kd, Vec3::Z);
    let ids: Vec<_> = model.triangles.iter().map(|t| t.material).collect();
    // Before any usemtl and for the unknown `chrome`: the default grey, index 3.
    assert_eq!(ids, [3, 2, 0, 3, 1, 3]);
    let unknown: Vec<_> = model.warnings.iter().filter(|w| w.contains("chrome")).collect();
    assert_eq!(unknown.len(), 1, "{:?}", model.warnings);
    assert!(unknown[0].contains("model.obj:11:"), "{}", unknown[0]);
    assert_eq!(model.warnings.len(), 1, "{:?}", model.warnings);
}

#[test]
fn several_libraries_on_one_line() {
    let fx = Fixture::new("several_libraries");
    fx.file("a.mtl", "newmtl first\nKd 1 0 0\n");
    fx.file("b.mtl", "newmtl second\nKd 0 1 0\n");
    fx.file("with space.mtl", "newmtl third\nKd 0 0 1\n");
    let model = fx
        .load(&format!(
            "mtllib\ta.mtl  b.mtl\nmtllib with space.mtl\n{TRIANGLE}usemtl second\nf 1 2 3\n\
             usemtl third\nf 1 2 3\n"
        ))
        .unwrap();
    let names: Vec<_> = model.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["first", "second", "third"]);
    let ids: Vec<_> = model.triangles.iter().map(|t| t.material).collect();
    assert_eq!(ids, [1, 2]);
}

/// Odd lines must give an error or a model, never a panic.
#[test]
fn odd_lines_never_panic() {
    let fx = Fixture::new("odd_lines");
    fx.file("m.mtl", "newmtl a\nKd 1 1 1\n");
    let odd = [
        "f 1/9223372036854775807 2 3",
        "f 1//-9223372036854775808 2 3",
        "f 1 2 3/99999999999999999999999",
        "f 1 2 +3",
        "f 1 2 3 1 2 3",
        "v 1 2 3 0",
        "v 1 2 3 1e-45",
        "v 1 2 3 a b c",
        "v 1 2 3 4 5",
        "vt 1 2 3 4",
        "o",
        "g",
        "usemtl",
        "usemtl \t ",
        "mtllib m.mtl m.mtl",
        "mtllib .",
        "f",
        "p 1",
        "l 1 2 3",
        "#",
        "\u{feff}v 1 1 1",
        "f 1 2 3 \u{00e9}",
        "curv 0 1 1 2",
    ];
    for line in odd {
        let text = format!("mtllib m.mtl\nusemtl a\n{TRIANGLE}{line}\nf 1 2 3\n");
        if let Err(err) = fx.load(&text) {
            assert_eq!(err.path, fx.dir.join("model.obj"), "{line}: {err}");
        }
    }
    let odd_mtl = ["Kd", "Kd 1 2", "Ka 1 1 1 1", "Ke -", "Ni", "illum -1", "newmtl", "Kd 1e40"];
    for line in odd_mtl {
        fs::write(fx.dir.join("m.mtl"), format!("newmtl a\n{line}\n")).unwrap();
        let text = format!("mtllib m.mtl\nusemtl a\n{TRIANGLE}f 1 2 3\n");
        let err = fx.load(&text).unwrap_err();
        assert_eq!((err.path, err.line), (fx.dir.join("m.mtl"), Some(2)), "{line}");
    }
    // Not UTF-8: the line of the bad byte.
    fs::write(fx.dir.join("model.obj"), b"v 0 0 0\nv 1 0 0\n# caf\xe9\n").unwrap();
    let err = load_obj(&fx.dir.join("model.obj")).unwrap_err();
    assert_error(&err, &fx.dir.join("model.obj"), Some(3), &["not valid UTF-8"]);
}

// ---------------------------------------------------------------------------------------
// View files

const VIEW: &str = "# a view\n1 2 3  # eye\n0 0 -1\n0 1 0\n0.1\n-1 1 -0.75 0.75\n2\n";

#[test]
fn view_file_is_read() {
    let fx = Fixture::new("view_ok");
    let path = fx.file("scene.view", VIEW);
    let view = read_view_file(&path).unwrap();
    assert_eq!(view.eye, Vec3::new(1.0, 2.0, 3.0));
    assert_eq!(view.gaze, Vec3::new(0.0, 0.0, -1.0));
    assert_eq!(view.up, Vec3::Y);
    assert_eq!(view.aperture, 0.1);
    assert_eq!((view.left, view.right, view.bottom, view.top), (-1.0, 1.0, -0.75, 0.75));
    assert_eq!(view.distance, 2.0);
    // All on one line is the same view.
    let one_line = parse_view("1 2 3 0 0 -1 0 1 0 0.1 -1 1 -0.75 0.75 2", &path).unwrap();
    assert_eq!(one_line, view);
}

#[test]
fn view_with_14_numbers() {
    let path = Path::new("short.view");
    let err = parse_view("0 0 0\n0 0 1\n0 1 0\n0 -1 1 -1 1\n\n", path).unwrap_err();
    assert_error(&err, path, Some(4), &["found 14 numbers", "15", "missing distance"]);
    let err = parse_view("0 0 0 0 0", path).unwrap_err();
    assert_error(&err, path, Some(1), &["found 5 numbers", "missing gaze direction z, up x"]);
    let err = parse_view("", path).unwrap_err();
    assert_error(&err, path, Some(1), &["found 0 numbers", "missing eye x"]);
}

#[test]
fn view_with_16_numbers() {
    let path = Path::new("long.view");
    let err = parse_view("0 0 0\n0 0 1\n0 1 0\n0 -1 1 -1 1 1\n7\n", path).unwrap_err();
    assert_error(&err, path, Some(5), &["found 16 numbers", "exactly 15"]);
}

#[test]
fn view_with_a_word() {
    let path = Path::new("word.view");
    let err = parse_view("0 0 0\n0 0 1\n0 one 0\n0 -1 1 -1 1 1\n", path).unwrap_err();
    assert_error(&err, path, Some(3), &["`one` is not a number", "up y"]);
}

#[test]
fn view_with_zero_gaze() {
    let path = Path::new("gaze.view");
    let err = parse_view("0 0 0\n0 0 0\n0 1 0\n0 -1 1 -1 1 1\n", path).unwrap_err();
    assert_error(&err, path, Some(2), &["gaze direction", "non-zero"]);
}

#[test]
fn view_with_zero_distance() {
    let path = Path::new("distance.view");
    let err = parse_view("0 0 0\n0 0 1\n0 1 0\n0 -1 1 -1 1\n0\n", path).unwrap_err();
    assert_error(&err, path, Some(5), &["distance", "greater than 0"]);
    let err = parse_view("0 0 0\n0 0 1\n0 1 0\n0 -1 1 -1 1\n-2\n", path).unwrap_err();
    assert_error(&err, path, Some(5), &["distance"]);
}

#[test]
fn other_view_errors() {
    let path = Path::new("bad.view");
    let cases = [
        ("0 0 0\n0 0 1\n0 0 0\n0 -1 1 -1 1 1\n", 3, "up vector is (0, 0, 0)"),
        ("0 0 0\n0 0 1\n0 0 -3\n0 -1 1 -1 1 1\n", 3, "parallel to the gaze"),
        ("0 0 0\n0 0 1\n0 1 0\n-0.5 -1 1 -1 1 1\n", 4, "aperture is negative"),
        ("0 0 0\n0 0 1\n0 1 0\n0\n1 1 -1 1 1\n", 5, "left and right are equal"),
        ("0 0 0\n0 0 1\n0 1 0\n0\n-1 1 2 2 1\n", 5, "bottom and top are equal"),
        ("0 0 0\n0 0 1\n0 1 0\n0 -1 1 -1 1\ninf\n", 5, "distance is inf"),
        ("0 NaN 0\n0 0 1\n0 1 0\n0 -1 1 -1 1 1\n", 1, "eye y is NaN"),
    ];
    for (text, line, needle) in cases {
        let err = parse_view(text, path).unwrap_err();
        assert_error(&err, path, Some(line), &[needle]);
    }
}

#[test]
fn missing_view_file() {
    let fx = Fixture::new("missing_view_file");
    let path = fx.dir.join("none.view");
    let err = read_view_file(&path).unwrap_err();
    assert_error(&err, &path, None, &["cannot read", "No such file or directory"]);
}

// ---------------------------------------------------------------------------------------
// Light files

#[test]
fn light_with_3_numbers_has_unit_intensity() {
    let fx = Fixture::new("light_3");
    let path = fx.file("scene.light", "# TRaX light\n1 2 3\n");
    let light = read_light_file(&path).unwrap();
    assert_eq!(light.position, Vec3::new(1.0, 2.0, 3.0));
    assert_eq!(light.intensity, Vec3::ONE);
}

#[test]
fn light_with_6_numbers() {
    let path = Path::new("six.light");
    let light = parse_light("1 2 3\n# intensity\n10 20 0\n", path).unwrap();
    assert_eq!(light.position, Vec3::new(1.0, 2.0, 3.0));
    assert_eq!(light.intensity, Vec3::new(10.0, 20.0, 0.0));
}

#[test]
fn light_with_4_numbers() {
    let path = Path::new("four.light");
    let err = parse_light("1 2 3\n4\n\n", path).unwrap_err();
    assert_error(&err, path, Some(2), &["found 4 numbers", "3 (position) or 6"]);
    let err = parse_light("1 2 3 4 5 6\n7\n", path).unwrap_err();
    assert_error(&err, path, Some(2), &["found 7 numbers"]);
    let err = parse_light("1 2\n", path).unwrap_err();
    assert_error(&err, path, Some(1), &["found 2 numbers"]);
}

#[test]
fn light_with_a_word() {
    let path = Path::new("word.light");
    let err = parse_light("1 2 3\n1 one 1\n", path).unwrap_err();
    assert_error(&err, path, Some(2), &["`one` is not a number", "intensity green"]);
}

#[test]
fn light_with_bad_values() {
    let path = Path::new("bad.light");
    let err = parse_light("1 2 3\n1 -1 1\n", path).unwrap_err();
    assert_error(&err, path, Some(2), &["intensity green", "negative"]);
    let err = parse_light("1 2 3\n1 1 inf\n", path).unwrap_err();
    assert_error(&err, path, Some(2), &["intensity blue is inf"]);
    let err = parse_light("1 NaN 3\n", path).unwrap_err();
    assert_error(&err, path, Some(1), &["position y is NaN"]);
}

// ---------------------------------------------------------------------------------------
// Scenes held in memory

/// The Cornell box's files held in memory under `dir`, where no file exists on disk.
fn cornell_in_memory(dir: &Path) -> MemoryFiles {
    let cornell = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/cornell");
    let mut files = MemoryFiles::new();
    for name in ["cornell.obj", "cornell.mtl", "cornell.view", "cornell.light"] {
        files.insert(dir.join(name), fs::read(cornell.join(name)).unwrap());
    }
    files
}

#[test]
fn a_scene_held_in_memory_loads_as_from_disk() {
    let dir = Path::new("(nowhere on disk)/cornell");
    assert!(!dir.exists());
    let files = cornell_in_memory(dir);
    let model = dir.join("cornell.obj");
    let ours = load_scene_with(&ScenePaths { model: model.clone(), ..Default::default() }, &files).unwrap();
    let disk = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/cornell/cornell.obj");
    let theirs = load_scene(&ScenePaths { model: disk, ..Default::default() }).unwrap();
    assert_eq!(ours.triangles, theirs.triangles);
    assert_eq!(ours.materials, theirs.materials);
    assert_eq!((ours.view, ours.light), (theirs.view, theirs.light));
    assert_eq!(ours.model_path, model);
    assert_eq!(ours.view_path, Some(dir.join("cornell.view")), "the view beside the model, in memory");
    assert_eq!(ours.light_path, Some(dir.join("cornell.light")));
    assert!(ours.warnings.is_empty(), "{:?}", ours.warnings);
}

#[test]
fn files_not_held_in_memory_come_from_disk() {
    let fx = Fixture::new("memory_and_disk");
    let light = fx.file("mine.light", "1 2 3\n4 5 6\n");
    let dir = Path::new("(nowhere on disk)/cornell");
    let files = cornell_in_memory(dir);
    let paths = ScenePaths { model: dir.join("cornell.obj"), view: None, light: Some(light.clone()) };
    let scene = load_scene_with(&paths, &files).unwrap();
    assert_eq!((scene.light.position, scene.light.intensity), (Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0)));
    assert_eq!(scene.light_path, Some(light));
    // A view file that is neither in memory nor on disk.
    let missing = fx.dir.join("absent.view");
    let paths = ScenePaths { view: Some(missing.clone()), ..paths };
    let err = load_scene_with(&paths, &files).unwrap_err();
    assert_error(&err, &missing, None, &["cannot read the file"]);
}

#[test]
fn errors_in_files_held_in_memory_name_them() {
    let dir = Path::new("(in memory)");
    let mut files = MemoryFiles::new();
    files.insert(dir.join("bad.obj"), b"mtllib bad.mtl\nv 0 0 0\n".to_vec());
    files.insert(dir.join("bad.mtl"), &b"newmtl m\nKd 1 2\n"[..]);
    let err = load_scene_with(&ScenePaths { model: dir.join("bad.obj"), ..Default::default() }, &files).unwrap_err();
    assert_error(&err, &dir.join("bad.mtl"), Some(2), &["Kd needs 1 number (grey) or 3 numbers", "found 2"]);
    files.insert(dir.join("bad.mtl"), &b"newmtl m\n"[..]);
    files.insert(dir.join("bad.obj"), &b"mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"[..]);
    files.insert(dir.join("bad.view"), &b"0 0 0\n"[..]);
    let err = load_scene_with(&ScenePaths { model: dir.join("bad.obj"), ..Default::default() }, &files).unwrap_err();
    assert_error(&err, &dir.join("bad.view"), Some(1), &["found 3 numbers but a view file needs 15"]);
}
