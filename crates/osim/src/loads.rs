//! OpenSim `ExternalLoads` (.xml) with their data file (.mot/.sto).
//!
//! Each `ExternalForce` names the body it acts on, the frames its force and point are
//! expressed in (`ground` or a body), and column-label prefixes for force, point and torque
//! (`ground_force_v` → `ground_force_vx`, `…vy`, `…vz`, matched by prefix as OpenSim does).
//! As in OpenSim's `ExternalForce`, every column is interpolated with the natural cubic
//! interpolating spline (`GCVSpline` of degree 3, error variance 0) over the data's own time
//! stamps, so loads can be evaluated at any time (the coordinate times). Values are not
//! filtered. Units: N, m, N·m.

use crate::dynamics::{AppliedLoad, Dynamics};
use crate::error::{OsimError, Result};
use crate::model::{child_text, read_file, OsimModel};
use crate::spline::NaturalSpline;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// One external force with its interpolated data.
#[derive(Debug, Clone)]
pub struct ExternalForce {
    /// Name attribute.
    pub name: String,
    /// Body index the force is applied to.
    pub body: usize,
    /// Body the force (and torque) vector is expressed in (0 = ground).
    pub force_frame: usize,
    /// Body the point is expressed in (0 = ground).
    pub point_frame: usize,
    /// Splines of force x, y, z.
    force: [NaturalSpline; 3],
    /// Splines of point x, y, z (`None`: applied at the body origin).
    point: Option<[NaturalSpline; 3]>,
    /// Splines of torque x, y, z (`None`: no torque).
    torque: Option<[NaturalSpline; 3]>,
}

/// A set of external forces bound to a model.
#[derive(Debug, Clone)]
pub struct ExternalLoads {
    /// The forces (disabled ones are skipped on reading).
    pub forces: Vec<ExternalForce>,
    /// Data file used.
    pub data_file: PathBuf,
}

fn xml_err(file: &Path, line: u32, element: &str, name: &str, message: String) -> OsimError {
    OsimError::Invalid {
        file: file.display().to_string(),
        line,
        element: element.into(),
        name: name.into(),
        message,
    }
}

impl ExternalLoads {
    /// Reads an ExternalLoads `.xml` for `model`. The data file is `data_file` if given,
    /// otherwise the `<datafile>` element resolved relative to the XML's directory.
    pub fn from_file(
        xml: impl AsRef<Path>,
        data_file: Option<&Path>,
        model: &OsimModel,
    ) -> Result<Self> {
        Self::read(xml.as_ref(), data_file, None, model)
    }

    /// As [`ExternalLoads::from_file`] with the data file `data_file` already read into `data`
    /// (e.g. on another thread while the model was being read); `data_file` names it in errors.
    pub fn from_file_with_data(
        xml: impl AsRef<Path>,
        data_file: &Path,
        data: myodyn_mocap::sto::Storage,
        model: &OsimModel,
    ) -> Result<Self> {
        Self::read(xml.as_ref(), Some(data_file), Some(data), model)
    }

    fn read(
        xml: &Path,
        data_file: Option<&Path>,
        data: Option<myodyn_mocap::sto::Storage>,
        model: &OsimModel,
    ) -> Result<Self> {
        let text = read_file(xml)?;
        let doc = roxmltree::Document::parse(&text).map_err(|e| OsimError::Xml {
            file: xml.display().to_string(),
            message: e.to_string(),
        })?;
        let el = doc
            .descendants()
            .find(|n| n.has_tag_name("ExternalLoads"))
            .ok_or_else(|| OsimError::Data {
                source_name: xml.display().to_string(),
                message: "no <ExternalLoads> element".into(),
            })?;
        let line = |n: roxmltree::Node| doc.text_pos_at(n.range().start).row;
        let data_path = match data_file {
            Some(p) => p.to_path_buf(),
            None => {
                let df = child_text(el, "datafile")
                    .filter(|s| !s.is_empty())
                    .ok_or_else(|| {
                        xml_err(
                            xml,
                            line(el),
                            "ExternalLoads",
                            el.attribute("name").unwrap_or(""),
                            "no <datafile> and no data file given".into(),
                        )
                    })?;
                xml.parent().unwrap_or(Path::new(".")).join(df)
            }
        };
        let data = match data {
            Some(d) => d,
            None => myodyn_mocap::sto::read(&data_path)?,
        };
        let time = &data.time;
        let mut forces = Vec::new();
        for f in el.descendants().filter(|n| n.has_tag_name("ExternalForce")) {
            let name = f.attribute("name").unwrap_or("").to_string();
            let ln = line(f);
            if child_text(f, "isDisabled").as_deref() == Some("true") {
                continue;
            }
            let body_of = |tag: &str, default: &str| -> Result<usize> {
                let b = child_text(f, tag)
                    .filter(|s| !s.is_empty())
                    .unwrap_or_else(|| default.to_string());
                model.body_index(&b).ok_or_else(|| {
                    xml_err(
                        xml,
                        ln,
                        "ExternalForce",
                        &name,
                        format!("<{tag}> '{b}' is not a body of the model"),
                    )
                })
            };
            let body = body_of("applied_to_body", "")?;
            let force_frame = body_of("force_expressed_in_body", "ground")?;
            let point_frame = body_of("point_expressed_in_body", "ground")?;
            let triple = |tag: &str, required: bool| -> Result<Option<[NaturalSpline; 3]>> {
                let id = child_text(f, tag).unwrap_or_default();
                if id.is_empty() || id == "Unassigned" {
                    if required {
                        return Err(xml_err(
                            xml,
                            ln,
                            "ExternalForce",
                            &name,
                            format!("<{tag}> is empty"),
                        ));
                    }
                    return Ok(None);
                }
                let idx: Vec<usize> = data
                    .labels
                    .iter()
                    .enumerate()
                    .filter(|(_, l)| l.starts_with(&id))
                    .map(|(i, _)| i)
                    .collect();
                if idx.len() != 3 {
                    return Err(OsimError::Data {
                        source_name: data_path.display().to_string(),
                        message: format!(
                            "ExternalForce '{name}' ({}:{ln}): identifier '{id}' matches {} columns {:?}, expected exactly 3",
                            xml.display(),
                            idx.len(),
                            idx.iter().map(|&i| data.labels[i].as_str()).collect::<Vec<_>>()
                        ),
                    });
                }
                let mk = |i: usize| {
                    NaturalSpline::new(2, time, &data.columns[i]).map_err(|m| OsimError::Data {
                        source_name: data_path.display().to_string(),
                        message: format!("column '{}': {m}", data.labels[i]),
                    })
                };
                Ok(Some([mk(idx[0])?, mk(idx[1])?, mk(idx[2])?]))
            };
            let force = triple("force_identifier", true)?.expect("required");
            let point = triple("point_identifier", false)?;
            let torque = triple("torque_identifier", false)?;
            forces.push(ExternalForce {
                name,
                body,
                force_frame,
                point_frame,
                force,
                point,
                torque,
            });
        }
        Ok(ExternalLoads {
            forces,
            data_file: data_path,
        })
    }

    /// Number of loads [`ExternalLoads::evaluate`] writes.
    pub fn len(&self) -> usize {
        self.forces.len()
    }

    /// True if there are no forces.
    pub fn is_empty(&self) -> bool {
        self.forces.is_empty()
    }

    /// Loads at time `t` (s) in ground, written into `out` (length [`ExternalLoads::len`]).
    /// Uses the body poses in `dynamics` when a force or point is expressed in a body, so
    /// call it after [`Dynamics::kinematics`] in that case.
    pub fn evaluate(&self, t: f64, dynamics: &Dynamics, out: &mut [AppliedLoad]) {
        for (f, o) in self.forces.iter().zip(out.iter_mut()) {
            let v = |s: &[NaturalSpline; 3]| {
                Vector3::new(s[0].eval(t, 0), s[1].eval(t, 0), s[2].eval(t, 0))
            };
            let mut force = v(&f.force);
            let mut torque = f.torque.as_ref().map(v).unwrap_or_else(Vector3::zeros);
            if f.force_frame != 0 {
                let r = dynamics.bodies[f.force_frame].r;
                force = r * force;
                torque = r * torque;
            }
            let point = match &f.point {
                Some(p) => {
                    let local = v(p);
                    if f.point_frame != 0 {
                        dynamics.bodies[f.point_frame].point(&local)
                    } else {
                        local
                    }
                }
                None => dynamics.bodies[f.body].p,
            };
            *o = AppliedLoad {
                body: f.body,
                force,
                point,
                torque,
            };
        }
    }
}
