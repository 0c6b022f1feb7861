//! Batch runs on the repository's real trials (Winter's walk, leg3; OpenSim's gait10dof18musc
//! walk, ID + SO + JointReaction): shards merged = unsharded, killed + resumed = uninterrupted,
//! broken trials reported by id, Parquet tables readable with the expected columns and rows.
//! Needs ../shared/data; prints `SKIPPED (data absent)` without it.

use myodyn_batch::{merge, run_batch, Manifest, Options, Shard};
use std::path::{Path, PathBuf};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");
const EX: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");

fn data_present() -> bool {
    let ok = Path::new(DATA).join("winter-gait/walk.trc").is_file() && Path::new(DATA).join("opensim-gait10dof18musc/subject01.osim").is_file();
    if !ok {
        println!("SKIPPED (data absent): {DATA}");
    }
    ok
}

/// A 12-trial manifest in `dir`: 6 leg3 + 4 OpenSim trials with varied mass, cut-off and time
/// window, and 2 broken ones (a missing file, a misspelt key); plus one whose static
/// optimization fails in every frame (reserves too weak), written by the test.
fn manifest(dir: &Path) -> PathBuf {
    let weak = std::fs::read_to_string(Path::new(DATA).join("opensim-gait10dof18musc/gait10dof_Reserve_Actuators.xml")).unwrap();
    let mut out = String::new();
    let mut rest = weak.as_str();
    while let Some(i) = rest.find("<optimal_force>") {
        out.push_str(&rest[..i]);
        let j = rest[i..].find("</optimal_force>").unwrap() + i + "</optimal_force>".len();
        out.push_str("<optimal_force>0.001</optimal_force>");
        rest = &rest[j..];
    }
    out.push_str(rest);
    let weak = out.replace("<min_control>-Inf</min_control>", "<min_control>-1</min_control>").replace("<max_control>Inf</max_control>", "<max_control>1</max_control>");
    std::fs::write(dir.join("weak_reserves.xml"), weak).unwrap();
    let mut m = format!("template = \"{EX}/winter/study.toml\"\n");
    for k in 0..6 {
        m.push_str(&format!("[[trial]]\nid = \"w{k}\"\nsubject = \"s{}\"\nmass_kg = {}\n[trial.set]\n\"markers.cutoff_hz\" = {}\n", k % 2, 50.0 + 3.0 * k as f64, 4.0 + k as f64));
    }
    m.push_str("[[trial]]\nid = \"broken_file\"\nsubject = \"s9\"\nmarkers = \"no/such/walk.trc\"\n");
    m.push_str("[[trial]]\nid = \"broken_key\"\nsubject = \"s9\"\n[trial.set]\n\"markers.cutof_hz\" = 6.0\n");
    std::fs::write(dir.join("walk.toml"), m).unwrap();
    // The OpenSim trials use a second template: a manifest has one, so the OpenSim ones go in
    // another manifest of the same folder only where a test needs them.
    let mut o = format!("template = \"{EX}/opensim_gait/study.toml\"\n");
    for k in 0..3 {
        o.push_str(&format!("[[trial]]\nid = \"o{k}\"\nsubject = \"s{}\"\n[trial.set]\n\"coordinates.cutoff_hz\" = {}\n\"time.start\" = {}\n\"time.end\" = {}\n", k % 2, 5.0 + k as f64, 0.5 + 0.1 * k as f64, 1.5 + 0.2 * k as f64));
    }
    o.push_str("[[trial]]\nid = \"so_fails\"\nsubject = \"s1\"\n[trial.set]\n\"muscles.actuators\" = \"weak_reserves.xml\"\n");
    std::fs::write(dir.join("osim.toml"), o).unwrap();
    dir.join("walk.toml")
}

fn opts(jobs: usize, shard: Shard) -> Options {
    Options { jobs, shard, ..Default::default() }
}

/// Every file under `dir/dataset` (name → bytes).
fn dataset(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir.join("dataset")).unwrap().map(|e| e.unwrap().path()).map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap())).collect();
    v.sort();
    v
}

/// Every CSV of every trial (relative path → bytes).
fn trial_csvs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v = Vec::new();
    for t in std::fs::read_dir(dir.join("trials")).unwrap() {
        let t = t.unwrap().path();
        for f in std::fs::read_dir(&t).unwrap() {
            let f = f.unwrap().path();
            if f.extension().is_some_and(|e| e == "csv") {
                v.push((format!("{}/{}", t.file_name().unwrap().to_string_lossy(), f.file_name().unwrap().to_string_lossy()), std::fs::read(&f).unwrap()));
            }
        }
    }
    v.sort();
    v
}

fn report_core(dir: &Path) -> serde_json::Value {
    let mut r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("batch_report.json")).unwrap()).unwrap();
    let o = r.as_object_mut().unwrap();
    o.remove("elapsed_s");
    o.remove("reused");
    o.remove("shards");
    r
}

fn quiet(_: myodyn_batch::Progress, _: &myodyn_batch::TrialRecord) {}

#[test]
fn shards_merged_equal_the_unsharded_run_and_failures_stay_with_their_trial() {
    if !data_present() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let mpath = manifest(tmp.path());
    let m = Manifest::load(&mpath).unwrap();
    let whole = tmp.path().join("whole");
    run_batch(&m, &whole, &opts(2, Shard { index: 0, count: 1 }), &quiet).unwrap();
    let r = report_core(&whole);
    assert_eq!(r["trials"], 8);
    assert_eq!(r["succeeded"], 6);
    let failed: Vec<&str> = r["failed"].as_array().unwrap().iter().map(|f| f["id"].as_str().unwrap()).collect();
    assert_eq!(failed, ["broken_file", "broken_key"]);
    assert!(r["failed"][0]["error"].as_str().unwrap().contains("no/such/walk.trc"), "{}", r["failed"][0]);
    assert!(r["failed"][1]["error"].as_str().unwrap().contains("set \"markers.cutof_hz\""), "{}", r["failed"][1]);
    // The long table holds every trial's rows, in manifest order, with trial and subject first.
    let jm = String::from_utf8(std::fs::read(whole.join("dataset/joint_moments.csv")).unwrap()).unwrap();
    let per: usize = (0..6).map(|k| std::fs::read_to_string(whole.join(format!("trials/w{k}/joint_moments.csv"))).unwrap().lines().count() - 1).sum();
    assert_eq!(jm.lines().count() - 1, per);
    assert!(jm.starts_with("trial,subject,time,"));
    let ids: Vec<&str> = jm.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    let mut order = ids.clone();
    order.dedup();
    assert_eq!(order, ["w0", "w1", "w2", "w3", "w4", "w5"]);
    // Sharded, with one job each, merged.
    let sharded = tmp.path().join("sharded");
    for i in 0..3 {
        let rep = run_batch(&m, &sharded, &opts(1, Shard { index: i, count: 3 }), &quiet).unwrap();
        assert!(rep.trials.iter().all(|t| t.index % 3 == i));
    }
    assert!(!sharded.join("batch_report.json").exists());
    merge(&sharded).unwrap();
    assert_eq!(report_core(&sharded), r);
    let (a, b) = (dataset(&whole), dataset(&sharded));
    assert_eq!(a.iter().map(|x| &x.0).collect::<Vec<_>>(), b.iter().map(|x| &x.0).collect::<Vec<_>>());
    for ((na, ba), (_, bb)) in a.iter().zip(&b) {
        assert!(ba == bb, "dataset/{na} differs between the unsharded and the merged sharded run");
    }
    assert_eq!(trial_csvs(&whole), trial_csvs(&sharded));
    // An incomplete set of shards does not merge.
    let part = tmp.path().join("part");
    run_batch(&m, &part, &opts(1, Shard { index: 1, count: 2 }), &quiet).unwrap();
    let e = merge(&part).unwrap_err();
    assert!(e.contains("1 of 2 shards"), "{e}");
}

#[test]
fn opensim_trials_time_windows_static_optimization_failure_and_timeout() {
    if !data_present() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    manifest(tmp.path());
    let m = Manifest::load(&tmp.path().join("osim.toml")).unwrap();
    let out = tmp.path().join("o");
    run_batch(&m, &out, &opts(2, Shard { index: 0, count: 1 }), &quiet).unwrap();
    let r = report_core(&out);
    assert_eq!(r["succeeded"], 3, "{r}");
    assert_eq!(r["failed"][0]["id"], "so_fails");
    let e = r["failed"][0]["error"].as_str().unwrap();
    assert!(e.contains("static optimization failed in") && e.contains("--max-failed-frames 0.5"), "{e}");
    // The window is the trial's: o0 covers 0.5–1.5 s (OpenSim stamps its frames up to 1e-6 s
    // early; the window takes them, with half a sample's tolerance).
    let k = std::fs::read_to_string(out.join("trials/o0/kinematics.csv")).unwrap();
    let t: Vec<f64> = k.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert!(t[0] >= 0.5 - 1e-5 && t[0] < 0.5 + 1.0 / 120.0 && *t.last().unwrap() <= 1.5 + 1e-5, "{} … {}", t[0], t.last().unwrap());
    // A failure is remembered for the same inputs; --retry-failed runs it again, and a looser
    // threshold lets it through.
    let again = run_batch(&m, &out, &opts(2, Shard { index: 0, count: 1 }), &quiet).unwrap();
    assert!(again.trials.iter().all(|t| t.status != myodyn_batch::TrialStatus::Ran));
    let mut o = opts(1, Shard { index: 0, count: 1 });
    o.retry_failed = true;
    o.max_failed_frames = 1.0;
    let retried = run_batch(&m, &out, &o, &quiet).unwrap();
    assert_eq!(retried.trials.iter().filter(|t| t.status == myodyn_batch::TrialStatus::Ran).map(|t| t.id.as_str()).collect::<Vec<_>>(), ["so_fails"]);
    // Timeout: nothing can finish in 1 µs; no trial folder appears for a timed-out trial.
    let out2 = tmp.path().join("t");
    let mut o = opts(2, Shard { index: 0, count: 1 });
    o.timeout = Some(std::time::Duration::from_micros(1));
    let rep = run_batch(&m, &out2, &o, &quiet).unwrap();
    assert!(rep.trials.iter().all(|t| t.error.as_deref().is_some_and(|e| e.contains("timed out"))), "{:?}", rep.trials);
    std::thread::sleep(std::time::Duration::from_millis(1500));
    assert_eq!(std::fs::read_dir(out2.join("trials")).unwrap().count(), 0);
}

/// Not a check by itself: the child process of `a_batch_killed_part_way_finishes_as_an_uninterrupted_one`
/// (runs only when MYODYN_BATCH_CHILD names a folder).
#[test]
fn child_batch_helper() {
    let Ok(dir) = std::env::var("MYODYN_BATCH_CHILD") else { return };
    let dir = PathBuf::from(dir);
    let m = Manifest::load(&dir.join("walk.toml")).unwrap();
    run_batch(&m, &dir.join("out"), &opts(1, Shard { index: 0, count: 1 }), &|_, _| std::thread::sleep(std::time::Duration::from_millis(30))).unwrap();
}

#[test]
fn a_batch_killed_part_way_finishes_as_an_uninterrupted_one() {
    if !data_present() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let mpath = manifest(tmp.path());
    let m = Manifest::load(&mpath).unwrap();
    let clean = tmp.path().join("clean");
    run_batch(&m, &clean, &opts(2, Shard { index: 0, count: 1 }), &quiet).unwrap();
    // A real kill (SIGKILL) of a child process running the batch, after some trials are done.
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "child_batch_helper", "--nocapture", "--test-threads=1"])
        .env("MYODYN_BATCH_CHILD", tmp.path())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let trials = tmp.path().join("out/trials");
    let t0 = std::time::Instant::now();
    loop {
        let n = std::fs::read_dir(&trials).map(|d| d.count()).unwrap_or(0);
        if n >= 2 || t0.elapsed().as_secs() > 60 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done_at_kill = std::fs::read_dir(&trials).unwrap().count();
    assert!((2..6).contains(&done_at_kill), "{done_at_kill} trials were done when the batch was killed");
    assert!(!tmp.path().join("out/batch_report.json").exists());
    let out = tmp.path().join("out");
    let rep = run_batch(&m, &out, &opts(2, Shard { index: 0, count: 1 }), &quiet).unwrap();
    let reused = rep.trials.iter().filter(|t| t.status == myodyn_batch::TrialStatus::Reused).count();
    assert!(reused >= 2, "{reused} reused");
    assert_eq!(report_core(&out), report_core(&clean));
    assert_eq!(dataset(&out), dataset(&clean));
    assert_eq!(trial_csvs(&out), trial_csvs(&clean));
    assert!(!out.join(".staging").join("0-of-1").exists());
}

#[test]
fn parquet_tables_read_back_with_their_columns_and_rows() {
    if !data_present() {
        return;
    }
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let tmp = tempfile::tempdir().unwrap();
    let mpath = manifest(tmp.path());
    let m = Manifest::load(&mpath).unwrap();
    let out = tmp.path().join("p");
    run_batch(&m, &out, &opts(2, Shard { index: 0, count: 1 }), &quiet).unwrap();
    for (name, _) in dataset(&out).iter().filter(|(n, _)| n.ends_with(".parquet")) {
        let csv = std::fs::read_to_string(out.join("dataset").join(name.replace(".parquet", ".csv"))).unwrap();
        let r = SerializedFileReader::new(std::fs::File::open(out.join("dataset").join(name)).unwrap()).unwrap();
        let md = r.metadata().file_metadata();
        assert_eq!(md.num_rows() as usize, csv.lines().count() - 1, "{name}");
        let cols: Vec<String> = md.schema_descr().columns().iter().map(|c| c.name().to_string()).collect();
        assert_eq!(cols.join(","), csv.lines().next().unwrap(), "{name}");
        // Values: the first row's numbers equal the CSV's.
        let row = r.get_row_iter(None).unwrap().next().unwrap().unwrap();
        let first: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
        for (k, (_, f)) in row.get_column_iter().enumerate() {
            if let parquet::record::Field::Double(x) = f {
                // bit for bit (an SD of one cycle is NaN in both)
                assert_eq!(x.to_bits(), first[k].parse::<f64>().unwrap().to_bits(), "{name}, column {}: {x} vs {}", cols[k], first[k]);
            }
        }
    }
}

#[test]
fn trial_studies_read_the_same_files_as_the_examples() {
    // The batch route (template tree, paths made absolute, study text re-parsed in the
    // manifest's folder) gives every example the input files `Study::load` gives it.
    let tmp = tempfile::tempdir().unwrap();
    for ex in std::fs::read_dir(EX).unwrap() {
        let dir = ex.unwrap().path();
        for f in std::fs::read_dir(&dir).unwrap() {
            let f = f.unwrap().path();
            if f.extension().is_none_or(|e| e != "toml") {
                continue;
            }
            let Ok(direct) = myodyn_analysis::study::Study::load(&f) else { continue };
            let m = format!("template = \"{}\"\n[[trial]]\nid = \"t\"\n", f.display());
            std::fs::write(tmp.path().join("m.toml"), m).unwrap();
            let man = Manifest::load(&tmp.path().join("m.toml")).unwrap();
            let s = man.study(&man.trials[0]).unwrap();
            let a: Vec<PathBuf> = direct.input_files().iter().map(|p| std::path::absolute(p).unwrap()).collect();
            assert_eq!(s.input_files(), a, "{}", f.display());
        }
    }
}

#[test]
fn manifest_errors_name_the_file_and_the_trial() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("m.toml");
    std::fs::write(&p, format!("template = \"{EX}/winter/study.toml\"\n[[trial]]\nid = \"a\"\n[[trial]]\nid = \"a\"\n")).unwrap();
    let e = Manifest::load(&p).unwrap_err().0;
    assert!(e.contains("m.toml") && e.contains("'a' appears more than once"), "{e}");
    std::fs::write(&p, format!("template = \"{EX}/winter/study.toml\"\n[[trial]]\nid = \"../x\"\n")).unwrap();
    let e = Manifest::load(&p).unwrap_err().0;
    assert!(e.contains("trial 1") && e.contains("../x"), "{e}");
    std::fs::write(&p, "template = \"nope.toml\"\n[[trial]]\nid = \"a\"\n").unwrap();
    let e = Manifest::load(&p).unwrap_err().0;
    assert!(e.contains("nope.toml"), "{e}");
    std::fs::write(&p, format!("template = \"{EX}/winter/study.toml\"\n[[trial]]\nid = \"a\"\nmarker = \"x\"\n")).unwrap();
    let e = Manifest::load(&p).unwrap_err().0;
    assert!(e.contains("marker"), "{e}");
    assert!(Shard::parse("3/3").is_err() && Shard::parse("x").is_err());
    assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
    let env = |v: &str| match v {
        "JOB_COMPLETION_INDEX" => Some("4".to_string()),
        "MYODYN_SHARDS" => Some("5".to_string()),
        _ => None,
    };
    assert_eq!(Shard::from_env(&env).unwrap(), Some(Shard { index: 4, count: 5 }));
    let env = |v: &str| (v == "SLURM_ARRAY_TASK_ID").then(|| "1".to_string());
    assert!(Shard::from_env(&env).unwrap_err().contains("SLURM_ARRAY_TASK_COUNT"));
}
