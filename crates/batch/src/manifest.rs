//! The batch manifest: a template study and the trials, each a few keys that fill or override
//! the template.
//!
//! `(manifest TOML, template study TOML) => (one checked Study per trial)`: the template's TOML
//! tree gets its relative paths made absolute (they are relative to the template), then the
//! trial's `markers`, `forces`, `mass_kg` and `[trial.set]` keys are written into the tree
//! (their relative paths stay relative and are resolved against the manifest's folder by
//! `Study::from_str`, which checks every key).

use myodyn_analysis::study::Study;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// An error of the manifest itself (not of one trial): the batch does not start.
#[derive(Debug, Clone, PartialEq)]
pub struct ManifestError(pub String);

impl std::fmt::Display for ManifestError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for ManifestError {}

macro_rules! merr {
    ($($t:tt)*) => { ManifestError(format!($($t)*)) };
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawManifest {
    template: PathBuf,
    #[serde(default, rename = "trial")]
    trials: Vec<RawTrial>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrial {
    id: String,
    template: Option<PathBuf>,
    markers: Option<String>,
    forces: Option<String>,
    mass_kg: Option<f64>,
    subject: Option<String>,
    /// `[trial.set]`: kept as pairs in file order (a `toml::Table` per trial is a B-tree node of
    /// about 650 bytes even for one key).
    #[serde(default, deserialize_with = "set_pairs")]
    set: Vec<(String, toml::Value)>,
}

fn set_pairs<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<(String, toml::Value)>, D::Error> {
    let t: toml::Table = Deserialize::deserialize(d)?;
    let mut v: Vec<(String, toml::Value)> = t.into_iter().collect();
    v.shrink_to_fit();
    Ok(v)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHead {
    template: PathBuf,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawChunk {
    #[serde(rename = "trial")]
    trials: Vec<RawTrial>,
}

/// Whether `line` is a `[[trial]]` header (spaces and a trailing comment allowed).
fn is_trial_header(line: &str) -> bool {
    let l = line.trim_start();
    let Some(rest) = l.strip_prefix("[[") else { return false };
    let Some(end) = rest.find("]]") else { return false };
    rest[..end].trim() == "trial" && { let after = rest[end + 2..].trim_start(); after.is_empty() || after.starts_with('#') }
}

/// The manifest parsed one `[[trial]]` at a time: a TOML parser holds the whole document's
/// tree (about 35 bytes per byte of text: 6 MB for a 1,000-trial manifest), so a large
/// manifest would set the batch's peak memory. `None` when the text does not split cleanly
/// (a header inside a multi-line string, keys after the trials, any error): the caller then
/// parses the whole text, which gives TOML's own error with its line.
fn parse_by_trial(text: &str) -> Option<RawManifest> {
    let mut starts: Vec<usize> = Vec::new();
    let mut off = 0;
    for line in text.split_inclusive('\n') {
        if is_trial_header(line) {
            starts.push(off);
        }
        off += line.len();
    }
    let head_end = *starts.first()?;
    let head: RawHead = toml::from_str(&text[..head_end]).ok()?;
    let mut trials = Vec::with_capacity(starts.len());
    for (k, &a) in starts.iter().enumerate() {
        let b = starts.get(k + 1).copied().unwrap_or(text.len());
        let chunk: RawChunk = toml::from_str(&text[a..b]).ok()?;
        if chunk.trials.len() != 1 {
            return None;
        }
        trials.extend(chunk.trials);
    }
    Some(RawManifest { template: head.template, trials })
}

/// One trial of the manifest.
#[derive(Debug, Clone)]
pub struct Trial {
    /// Position in the manifest (0-based).
    pub index: usize,
    /// Unique id; the trial's folder is `DIR/trials/<id>/`.
    pub id: String,
    /// Grouping key for the dataset tables (empty when not given).
    pub subject: String,
    /// The trial's keys (its study is made when it runs: [`Manifest::study`], so a large
    /// manifest holds no studies).
    keys: RawTrial,
    /// Which of the manifest's templates.
    template: usize,
}

/// A manifest: the template and the trials, in order.
#[derive(Debug, Clone)]
pub struct Manifest {
    /// The manifest file (or `<glob>` for one built from files).
    pub path: PathBuf,
    /// The template study file.
    pub template: PathBuf,
    /// The trials in manifest order.
    pub trials: Vec<Trial>,
    /// XXH3-128 of the manifest text, hex.
    pub hash: String,
    /// The manifest's folder and file name (what [`Manifest::study_path`] joins).
    base: PathBuf,
    fname: String,
    /// The templates' TOML trees (paths made absolute).
    templates: Vec<toml::Table>,
}

/// Keys of the study schema that hold paths (what `Study::resolve_paths` resolves). A test
/// checks that every example study's input files come out the same through the batch route.
const PATH_KEYS: &[&[&str]] = &[
    &["markers", "file"],
    &["markers", "ik_tasks"],
    &["markers", "static"],
    &["forces", "file"],
    &["forces", "loads"],
    &["model", "osim"],
    &["coordinates", "file"],
    &["muscles", "actuators"],
    &["scale", "setup"],
    &["scale", "static"],
    &["scale", "marker_set"],
    &["scale", "ik_tasks"],
    &["output", "normal_band"],
];

fn valid_id(id: &str) -> bool {
    !id.is_empty() && id != "." && id != ".." && id.len() <= 200 && id.bytes().all(|b| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'.'))
}

impl Manifest {
    /// Read a manifest file.
    pub fn load(path: &Path) -> Result<Self, ManifestError> {
        let text = std::fs::read_to_string(path).map_err(|e| merr!("cannot read manifest {}: {e}", path.display()))?;
        Self::from_str(&text, path)
    }

    /// Parse manifest text; `path` names it in errors and anchors its relative paths.
    pub fn from_str(text: &str, path: &Path) -> Result<Self, ManifestError> {
        let raw: RawManifest = match parse_by_trial(text) {
            Some(r) => r,
            None => toml::from_str(text).map_err(|e| merr!("{}: {e}", path.display()))?,
        };
        let base = path.parent().unwrap_or(Path::new("."));
        let template = base.join(&raw.template);
        let mut templates: Vec<(PathBuf, toml::Table)> = Vec::new();
        let tree_index = |templates: &mut Vec<(PathBuf, toml::Table)>, t: &Path| -> Result<usize, ManifestError> {
            if let Some(k) = templates.iter().position(|(p, _)| p == t) {
                return Ok(k);
            }
            templates.push((t.to_path_buf(), template_tree(t, path)?));
            Ok(templates.len() - 1)
        };
        tree_index(&mut templates, &template)?;
        let fname = path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| "manifest".into());
        let mut trials = Vec::with_capacity(raw.trials.len());
        let mut seen = std::collections::HashSet::new();
        for (index, t) in raw.trials.into_iter().enumerate() {
            if !valid_id(&t.id) {
                return Err(merr!("{}: trial {} has id '{}': expected letters, digits, '_', '-' or '.' (it names a folder)", path.display(), index + 1, t.id));
            }
            if !seen.insert(t.id.clone()) {
                return Err(merr!("{}: trial id '{}' appears more than once (ids must be unique)", path.display(), t.id));
            }
            let ti = match &t.template {
                Some(p) => tree_index(&mut templates, &base.join(p))?,
                None => 0,
            };
            // The id and subject live in the Trial; the keys keep what makes the study.
            let mut t = t;
            let id = std::mem::take(&mut t.id);
            let subject = t.subject.take().unwrap_or_default();
            t.template = None;
            trials.push(Trial { index, id, subject, keys: t, template: ti });
        }
        if trials.is_empty() {
            return Err(merr!("{}: no [[trial]] entries", path.display()));
        }
        let hash = format!("{:032x}", xxhash_rust::xxh3::xxh3_128(text.as_bytes()));
        trials.shrink_to_fit();
        Ok(Manifest { path: path.to_path_buf(), template, trials, hash, base: base.to_path_buf(), fname, templates: templates.into_iter().map(|(_, t)| t).collect() })
    }

    /// The name the trial's study errors use (`manifest.toml[trial <id>]`, in the manifest's
    /// folder).
    pub fn study_path(&self, trial: &Trial) -> PathBuf {
        self.base.join(format!("{}[trial {}]", self.fname, trial.id))
    }

    /// `(trial) => (its checked study)`, or why it cannot be made (a failure of this trial).
    pub fn study(&self, trial: &Trial) -> Result<Study, String> {
        trial_study(&self.templates[trial.template], &trial.keys, &self.study_path(trial))
    }

    /// Build a manifest from the files matching `pattern` (`*` and `?` within one path
    /// component; relative to the current folder): one trial per file, in sorted order, its
    /// id the path without extension with `/` as `_`, its subject the file's folder name; a
    /// `.c3d` fills `markers` and `forces`, any other file `markers`.
    pub fn from_glob(pattern: &str, template: &Path) -> Result<Self, ManifestError> {
        let files = glob(pattern).map_err(|e| merr!("--glob '{pattern}': {e}"))?;
        if files.is_empty() {
            return Err(merr!("--glob '{pattern}': no file matches"));
        }
        let text = glob_manifest_text(&files, template);
        Self::from_str(&text, Path::new("./<glob>"))
    }
}

/// `(template study file) => (its TOML tree, relative paths made absolute)`; the template must
/// itself be a valid study.
fn template_tree(template: &Path, manifest: &Path) -> Result<toml::Table, ManifestError> {
    let template_abs = std::path::absolute(template).map_err(|e| merr!("{}: template {}: {e}", manifest.display(), template.display()))?;
    let ttext = std::fs::read_to_string(&template_abs).map_err(|e| merr!("{}: cannot read the template study {}: {e}", manifest.display(), template.display()))?;
    let mut tree: toml::Table = toml::from_str(&ttext).map_err(|e| merr!("{}: {e}", template.display()))?;
    Study::from_str(&ttext, &template_abs).map_err(|e| merr!("{}: the template is not a valid study: {e}", manifest.display()))?;
    let tdir = template_abs.parent().unwrap_or(Path::new("/"));
    for key in PATH_KEYS {
        if let Some(toml::Value::String(s)) = get_mut(&mut tree, key) {
            let p = Path::new(s.as_str());
            if !s.is_empty() && p.is_relative() {
                *s = tdir.join(p).display().to_string();
            }
        }
    }
    Ok(tree)
}

/// The manifest text `from_glob` generates (paths relative to the current folder).
pub fn glob_manifest_text(files: &[PathBuf], template: &Path) -> String {
    let q = |s: &str| toml::Value::String(s.to_string()).to_string();
    let mut text = format!("template = {}\n", q(&template.display().to_string()));
    for f in files {
        let stem = f.with_extension("");
        // the path's own components: no leading `/`, `./` or `../` (they gave ids `.._shared_…`)
        let named: PathBuf = stem.components().filter(|c| matches!(c, std::path::Component::Normal(_))).collect();
        let id: String = named.display().to_string().chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '.' { c } else { '_' }).collect();
        let subject = f.parent().and_then(|p| p.file_name()).map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let fs = f.display().to_string();
        text.push_str(&format!("\n[[trial]]\nid = {}\nmarkers = {}\n", q(&id), q(&fs)));
        if f.extension().is_some_and(|e| e.eq_ignore_ascii_case("c3d")) {
            text.push_str(&format!("forces = {}\n", q(&fs)));
        }
        if !subject.is_empty() {
            text.push_str(&format!("subject = {}\n", q(&subject)));
        }
    }
    text
}

fn get_mut<'a>(tree: &'a mut toml::Table, key: &[&str]) -> Option<&'a mut toml::Value> {
    let (last, head) = key.split_last()?;
    let mut t = tree;
    for k in head {
        t = t.get_mut(*k)?.as_table_mut()?;
    }
    t.get_mut(*last)
}

/// Write `value` at the dotted `key`, creating tables; a table value given where the template
/// has a table is merged key by key.
fn set_key(tree: &mut toml::Table, key: &[&str], value: toml::Value) -> Result<(), String> {
    let (last, head) = key.split_last().ok_or("an empty key")?;
    let mut t = &mut *tree;
    for k in head {
        let e = t.entry(k.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = e.as_table_mut().ok_or_else(|| format!("'{}': '{k}' is not a table in the template", key.join(".")))?;
    }
    match value {
        toml::Value::Table(sub) if t.get(*last).is_some_and(|v| v.is_table()) => {
            for (k, v) in sub {
                let mut full: Vec<&str> = key.to_vec();
                full.push(&k);
                set_key(tree, &full, v)?;
            }
        }
        v => {
            t.insert(last.to_string(), v);
        }
    }
    Ok(())
}

fn trial_study(template: &toml::Table, t: &RawTrial, study_path: &Path) -> Result<Study, String> {
    let mut tree = template.clone();
    let mut put = |key: &str, v: toml::Value| -> Result<(), String> {
        let parts: Vec<&str> = key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(format!("[trial.set] key '{key}': expected dotted study keys such as \"markers.cutoff_hz\""));
        }
        set_key(&mut tree, &parts, v)
    };
    if let Some(m) = &t.markers {
        put("markers.file", toml::Value::String(m.clone()))?;
    }
    if let Some(f) = &t.forces {
        put("forces.file", toml::Value::String(f.clone()))?;
    }
    if let Some(m) = t.mass_kg {
        put("subject.mass_kg", toml::Value::Float(m))?;
    }
    for (k, v) in &t.set {
        put(k, v.clone())?;
    }
    let text = toml::to_string(&tree).map_err(|e| format!("{}: {e}", study_path.display()))?;
    Study::from_str(&text, study_path).map_err(|e| {
        let mut given: Vec<String> = [("markers", t.markers.is_some()), ("forces", t.forces.is_some()), ("mass_kg", t.mass_kg.is_some())].iter().filter(|(_, g)| *g).map(|(k, _)| k.to_string()).collect();
        given.extend(t.set.iter().map(|(k, _)| format!("set \"{k}\"")));
        let given = if given.is_empty() { "none".to_string() } else { given.join(", ") };
        format!("{} (the trial's study is its template with the trial's keys: {given})", e.to_string().trim_end())
    })
}

/// Files matching `pattern`: `*` / `?` inside components, literal components otherwise.
fn glob(pattern: &str) -> Result<Vec<PathBuf>, String> {
    let absolute = pattern.starts_with('/');
    let comps: Vec<&str> = pattern.split('/').filter(|c| !c.is_empty() && *c != ".").collect();
    let mut cur: Vec<PathBuf> = vec![if absolute { PathBuf::from("/") } else { PathBuf::new() }];
    for (i, c) in comps.iter().enumerate() {
        let last = i + 1 == comps.len();
        let mut next = Vec::new();
        for dir in &cur {
            if !c.contains(['*', '?']) {
                let p = dir.join(c);
                if (last && p.is_file()) || (!last && p.is_dir()) {
                    next.push(p);
                }
                continue;
            }
            let rd = if dir.as_os_str().is_empty() { Path::new(".") } else { dir.as_path() };
            let Ok(entries) = std::fs::read_dir(rd) else { continue };
            let mut names: Vec<String> = entries.filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).collect();
            names.sort();
            for n in names {
                if n.starts_with('.') || !wild(c.as_bytes(), n.as_bytes()) {
                    continue;
                }
                let p = dir.join(&n);
                if (last && p.is_file()) || (!last && p.is_dir()) {
                    next.push(p);
                }
            }
        }
        cur = next;
    }
    cur.sort();
    Ok(cur)
}

fn wild(p: &[u8], s: &[u8]) -> bool {
    match (p.first(), s.first()) {
        (None, None) => true,
        (Some(b'*'), _) => wild(&p[1..], s) || (!s.is_empty() && wild(p, &s[1..])),
        (Some(b'?'), Some(_)) => wild(&p[1..], &s[1..]),
        (Some(a), Some(b)) if a == b => wild(&p[1..], &s[1..]),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wildcards() {
        assert!(wild(b"*.c3d", b"walk1.c3d"));
        assert!(!wild(b"*.c3d", b"walk1.trc"));
        assert!(wild(b"s?_*", b"s1_x"));
        assert!(!wild(b"s?_*", b"s12_x"));
    }

    #[test]
    fn glob_ids_leave_out_leading_parent_folders() {
        let t = glob_manifest_text(&[PathBuf::from("../shared/data/c3d/walk 1.c3d"), PathBuf::from("./s2/b.trc"), PathBuf::from("/abs/c.c3d")], Path::new("t.toml"));
        assert!(t.contains("id = \"shared_data_c3d_walk_1\"") && t.contains("id = \"s2_b\"") && t.contains("id = \"abs_c\""), "{t}");
    }

    #[test]
    fn ids_are_folder_names() {
        assert!(valid_id("s01_walk1"));
        assert!(!valid_id("../x"));
        assert!(!valid_id("a/b"));
        assert!(!valid_id(""));
    }

    fn pairs(m: &RawManifest) -> Vec<(String, Option<String>, Option<f64>, Vec<(String, toml::Value)>)> {
        m.trials.iter().map(|t| (t.id.clone(), t.markers.clone(), t.mass_kg, t.set.clone())).collect()
    }

    #[test]
    fn trial_by_trial_parse_equals_the_whole_document() {
        let text = "# a manifest\ntemplate = \"study.toml\"\n\n[[trial]]\nid = \"a\"\nmarkers = \"a.trc\"\nmass_kg = 70.5\n[trial.set]\n\"markers.cutoff_hz\" = 8.0\n\"subject.name\" = \"x\"\n\n  [[ trial ]]  # the second\nid = \"b\"\nset = { \"forces.threshold_n\" = 30.0 }\n[[trial]]\nid = \"c\"\n";
        let whole: RawManifest = toml::from_str(text).unwrap();
        let split = parse_by_trial(text).expect("splits");
        assert_eq!(split.template, whole.template);
        assert_eq!(pairs(&split), pairs(&whole));
        assert_eq!(split.trials.len(), 3);
        assert_eq!(split.trials[0].set.len(), 2);
    }

    #[test]
    fn a_manifest_that_does_not_split_is_parsed_whole() {
        // A header line inside a multi-line string: splitting would cut the string.
        let text = "template = \"s.toml\"\n[[trial]]\nid = \"a\"\n[trial.set]\n\"subject.note\" = \"\"\"\n[[trial]]\n\"\"\"\n";
        assert!(parse_by_trial(text).is_none());
        let whole: RawManifest = toml::from_str(text).unwrap();
        assert_eq!(whole.trials.len(), 1);
        // An error is TOML's own, with the line of the whole text.
        let bad = "template = \"s.toml\"\n[[trial]]\nid = \"a\"\n[[trial]]\nid = 3\n";
        assert!(parse_by_trial(bad).is_none());
        let e = Manifest::from_str(bad, Path::new("/nowhere/m.toml")).unwrap_err().0;
        assert!(e.contains("line 5"), "{e}");
    }
}
