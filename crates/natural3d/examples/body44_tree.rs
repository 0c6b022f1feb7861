//! Writes the joint-coordinate tree of the golden body44 instance
//! ([`myodyn_natural3d::samples::body44_golden`]: 75 kg, 1.78 m, non-zero locked angles) as
//! JSON ([`myodyn_natural3d::samples::tree_parameters_json`]), for
//! `tools/golden/natural3d_body44.py`, which builds the same tree in Pinocchio.
//!
//! `cargo run -p myodyn-natural3d --example body44_tree -- <out.json>` (stdout without a path).

use myodyn_natural3d::samples::{body44_golden, tree_parameters_json};

fn main() {
    // compact, one body per line (diff-friendly); numbers are shortest round-trip decimals
    let mut tree = tree_parameters_json(&body44_golden());
    let bodies = tree
        .as_object_mut()
        .and_then(|o| o.remove("bodies"))
        .expect("the tree has bodies");
    let head = serde_json::to_string(&tree).expect("a JSON value serialises");
    let rows: Vec<String> = bodies
        .as_array()
        .expect("bodies is an array")
        .iter()
        .map(|b| serde_json::to_string(b).expect("a JSON value serialises"))
        .collect();
    let text = format!(
        "{},\n\"bodies\": [\n{}\n]}}",
        head.trim_end_matches('}'),
        rows.join(",\n")
    );
    match std::env::args().nth(1) {
        Some(path) => {
            if let Err(e) = std::fs::write(&path, text + "\n") {
                eprintln!("body44_tree: cannot write {path}: {e}");
                std::process::exit(1);
            }
        }
        None => println!("{text}"),
    }
}
