//! Prints every parameter of a C3D file: `cargo run --example c3d_params -- FILE.c3d [GROUP]`.
use myodyn_mocap::c3d;
use myodyn_mocap::c3d::ParamData;

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: c3d_params FILE.c3d [GROUP]");
        std::process::exit(2);
    };
    let group = args.next();
    let c = match c3d::read(std::path::Path::new(&path)) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    println!(
        "processor {}, {:?}, {} frames from {}, {} points, {} analog channels x {} samples/frame",
        c.processor.name(),
        c.storage,
        c.n_frames,
        c.first_frame,
        c.points.len(),
        c.analog.labels.len(),
        c.analog.samples_per_frame
    );
    for p in &c.parameters.params {
        if group
            .as_deref()
            .is_some_and(|g| !p.group.eq_ignore_ascii_case(g))
        {
            continue;
        }
        let vals = match &p.data {
            ParamData::Char(_) => format!("{:?}", p.as_strings()),
            _ => format!("{:?}", p.as_f64s()),
        };
        let vals = if vals.len() > 400 {
            format!("{}...", &vals[..400])
        } else {
            vals
        };
        println!("{}:{} dims {:?} = {}", p.group, p.name, p.dims, vals);
    }
    for w in &c.warnings {
        println!("warning: {w}");
    }
}
