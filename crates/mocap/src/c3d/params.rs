//! The C3D parameter section: groups and parameters.

use super::bytes::{Bytes, Processor};
use crate::error::Result;

/// Values of one parameter, decoded with the file's processor type.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamData {
    /// Type -1: characters (`dims[0]` is the string length, further dims count strings).
    Char(Vec<u8>),
    /// Type 1: bytes.
    Byte(Vec<u8>),
    /// Type 2: 16-bit signed integers (some parameters, e.g. `USED`, are meant as unsigned:
    /// see [`Parameter::as_u16s`]).
    Int(Vec<i16>),
    /// Type 4: 32-bit floats, widened to f64 (DEC floats converted).
    Float(Vec<f64>),
}

/// A C3D parameter (`GROUP:NAME`).
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Name of the group it belongs to (upper case as stored).
    pub group: String,
    /// Parameter name.
    pub name: String,
    /// Description text.
    pub description: String,
    /// Dimensions (first varies fastest); empty for a scalar.
    pub dims: Vec<usize>,
    /// Values.
    pub data: ParamData,
    /// True if the name length byte was negative ("locked").
    pub locked: bool,
    /// Byte offset of the parameter record in the file.
    pub offset: usize,
}

impl Parameter {
    /// Number of values (product of dims; 1 for a scalar).
    pub fn len(&self) -> usize {
        match &self.data {
            ParamData::Char(v) | ParamData::Byte(v) => v.len(),
            ParamData::Int(v) => v.len(),
            ParamData::Float(v) => v.len(),
        }
    }

    /// True if the parameter holds no value.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Numeric values as f64 (integers as signed; characters give an empty vector).
    pub fn as_f64s(&self) -> Vec<f64> {
        match &self.data {
            ParamData::Char(_) => Vec::new(),
            ParamData::Byte(v) => v.iter().map(|&b| b as f64).collect(),
            ParamData::Int(v) => v.iter().map(|&b| b as f64).collect(),
            ParamData::Float(v) => v.clone(),
        }
    }

    /// Integer values, with 16-bit integers read as unsigned (for counts such as
    /// `POINT:USED` that may exceed 32767); floats are truncated if integral, else skipped.
    pub fn as_u16s(&self) -> Vec<u32> {
        match &self.data {
            ParamData::Char(_) => Vec::new(),
            ParamData::Byte(v) => v.iter().map(|&b| b as u32).collect(),
            ParamData::Int(v) => v.iter().map(|&b| b as u16 as u32).collect(),
            ParamData::Float(v) => v
                .iter()
                .filter(|x| x.fract() == 0.0 && **x >= 0.0 && **x < 4.3e9)
                .map(|&x| x as u32)
                .collect(),
        }
    }

    /// Signed integer values (floats rounded toward zero).
    pub fn as_i64s(&self) -> Vec<i64> {
        match &self.data {
            ParamData::Char(_) => Vec::new(),
            ParamData::Byte(v) => v.iter().map(|&b| b as i64).collect(),
            ParamData::Int(v) => v.iter().map(|&b| b as i64).collect(),
            ParamData::Float(v) => v
                .iter()
                .filter(|x| x.is_finite())
                .map(|&x| x as i64)
                .collect(),
        }
    }

    /// First numeric value.
    pub fn first_f64(&self) -> Option<f64> {
        self.as_f64s().first().copied()
    }

    /// Character data as strings: `dims[0]` characters each, trailing blanks and NULs removed.
    /// A numeric parameter gives an empty vector.
    pub fn as_strings(&self) -> Vec<String> {
        let ParamData::Char(v) = &self.data else {
            return Vec::new();
        };
        let width = match self.dims.first() {
            Some(&w) if w > 0 => w,
            Some(_) => return Vec::new(),
            None => v.len().max(1),
        };
        v.chunks(width)
            .map(|c| {
                let s: String = c
                    .iter()
                    .map(|&b| {
                        if b.is_ascii() {
                            b as char
                        } else {
                            char::from(b)
                        }
                    })
                    .collect();
                s.trim_end_matches([' ', '\0'])
                    .trim_start_matches('\0')
                    .to_string()
            })
            .collect()
    }
}

/// A parameter group.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Group number (positive, as used by its parameters).
    pub id: u8,
    /// Group name.
    pub name: String,
    /// Description text.
    pub description: String,
}

/// All groups and parameters of a file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Parameters {
    /// Groups in file order.
    pub groups: Vec<Group>,
    /// Parameters in file order (their `group` field names the group).
    pub params: Vec<Parameter>,
    /// Byte offset of the parameter section in the file.
    pub section_offset: usize,
}

impl Parameters {
    /// The parameter `group:name` (case-insensitive; the first if the file repeats it).
    pub fn get(&self, group: &str, name: &str) -> Option<&Parameter> {
        self.params
            .iter()
            .find(|p| p.group.eq_ignore_ascii_case(group) && p.name.eq_ignore_ascii_case(name))
    }

    /// Byte offset of `group:name` if present, else of the parameter section (for errors).
    pub fn offset_of(&self, group: &str, name: &str) -> u64 {
        self.get(group, name)
            .map_or(self.section_offset, |p| p.offset) as u64
    }

    /// True if the group exists (or any parameter names it).
    pub fn has_group(&self, group: &str) -> bool {
        self.groups
            .iter()
            .any(|g| g.name.eq_ignore_ascii_case(group))
            || self
                .params
                .iter()
                .any(|p| p.group.eq_ignore_ascii_case(group))
    }

    /// Strings of `group:base`, `group:base2`, `group:base3`, ... concatenated (C3D stores
    /// more than 255 labels in continuation parameters).
    pub fn strings_continued(&self, group: &str, base: &str) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(p) = self.get(group, base) {
            out.extend(p.as_strings());
        }
        for k in 2..100 {
            match self.get(group, &format!("{base}{k}")) {
                Some(p) => out.extend(p.as_strings()),
                None => break,
            }
        }
        out
    }
}

/// Parses the parameter section that starts at byte `start` (its 4-byte header already
/// checked) and declares `n_blocks` 512-byte blocks. As ezc3d does, the list is read until its
/// end marker (a zero name length or group id, or a zero offset to the next item), which may
/// lie past the declared blocks (some writers, e.g. Peak Performance, declare too few): the
/// reading stops at `limit` (the data start, or the end of the file). A problem past the
/// declared blocks ends the list with a warning instead of an error. Problems that still let
/// the rest be read are pushed to `warnings`.
pub(crate) fn parse_parameters(
    b: &Bytes<'_>,
    proc_: Processor,
    start: usize,
    n_blocks: usize,
    limit: usize,
    warnings: &mut Vec<String>,
) -> Result<Parameters> {
    let declared_end = start + n_blocks.max(1) * 512;
    let end = limit.min(b.data.len()).max(start + 4);
    let mut past_declared = false;
    let mut groups: Vec<Group> = Vec::new();
    let mut raw_params: Vec<(u8, Parameter)> = Vec::new();
    let mut pos = start + 4;
    loop {
        if pos + 2 > end {
            warnings.push(format!("the parameter list runs to byte {pos} (the data start or the end of the file) without an end marker"));
            break;
        }
        let nlen = b.data[pos] as i8;
        let gid = b.data[pos + 1] as i8;
        if nlen == 0 || gid == 0 {
            break;
        }
        if pos >= declared_end && !past_declared {
            past_declared = true;
            warnings.push(format!(
                "the parameter section declares {n_blocks} blocks (to byte {declared_end}) but its list goes on at byte {pos}; read on to its end marker"
            ));
        }
        let item = parse_item(b, proc_, pos, nlen, gid);
        let (next, off_pos) = match item {
            Ok((next, off_pos, Item::Group(g))) => {
                groups.push(g);
                (next, off_pos)
            }
            Ok((next, off_pos, Item::Param(gid, p))) => {
                raw_params.push((gid, p));
                (next, off_pos)
            }
            Err(e) if past_declared => {
                warnings.push(format!(
                    "the parameter list past the declared blocks ends at byte {pos}: {}",
                    e.message
                ));
                break;
            }
            Err(e) => return Err(e),
        };
        if next == 0 {
            break;
        }
        if next < 0 {
            warnings.push(format!("negative offset {next} to the next parameter at byte {off_pos}; the parameter list ends there"));
            break;
        }
        pos = off_pos + next as usize;
    }
    let mut params = Vec::with_capacity(raw_params.len());
    for (gid, mut p) in raw_params {
        match groups.iter().find(|g| g.id == gid) {
            Some(g) => p.group = g.name.clone(),
            None => {
                warnings.push(format!("parameter '{}' belongs to group {gid}, which the file does not define; ignored", p.name));
                continue;
            }
        }
        if params
            .iter()
            .any(|q: &Parameter| q.group == p.group && q.name == p.name)
        {
            warnings.push(format!(
                "parameter {}:{} is defined twice; the first definition is used",
                p.group, p.name
            ));
        }
        params.push(p);
    }
    let mut seen: Vec<&str> = Vec::new();
    for g in &groups {
        if seen.iter().any(|s| s.eq_ignore_ascii_case(&g.name)) {
            warnings.push(format!(
                "group {} is defined twice; parameters of both are kept",
                g.name
            ));
        }
        seen.push(&g.name);
    }
    Ok(Parameters {
        groups,
        params,
        section_offset: start,
    })
}

enum Item {
    Group(Group),
    Param(u8, Parameter),
}

/// (bytes at `pos`: one group or parameter record) => (offset to the next item, position of
/// that offset word, the item).
fn parse_item(
    b: &Bytes<'_>,
    proc_: Processor,
    pos: usize,
    nlen: i8,
    gid: i8,
) -> Result<(i64, usize, Item)> {
    let locked = nlen < 0;
    let n = nlen.unsigned_abs() as usize;
    let name_bytes = b.slice(pos + 2, n, "a parameter name")?;
    let name: String = name_bytes
        .iter()
        .map(|&c| c as char)
        .collect::<String>()
        .trim()
        .to_string();
    let off_pos = pos + 2 + n;
    let next = proc_.i16(b.arr2(off_pos, "a parameter's offset to the next item")?) as i64;
    let mut q = off_pos + 2;
    if gid < 0 {
        let dlen = b.u8(q, "a group description length")? as usize;
        let desc = b.slice(q + 1, dlen, "a group description")?;
        Ok((
            next,
            off_pos,
            Item::Group(Group {
                id: gid.unsigned_abs(),
                name,
                description: String::from_utf8_lossy(desc).trim().to_string(),
            }),
        ))
    } else {
        let ty = b.u8(q, "a parameter data type")? as i8;
        let elem = match ty {
            -1 | 1 => 1usize,
            2 => 2,
            4 => 4,
            _ => {
                return Err(b.err(
                    q,
                    format!("parameter '{name}': expected data type -1, 1, 2 or 4, found {ty}"),
                ))
            }
        };
        let nd = b.u8(q + 1, "a parameter dimension count")? as usize;
        let dims: Vec<usize> = b
            .slice(q + 2, nd, "parameter dimensions")?
            .iter()
            .map(|&d| d as usize)
            .collect();
        let count = dims
            .iter()
            .try_fold(1usize, |a, &d| a.checked_mul(d))
            .filter(|c| c.checked_mul(elem).is_some_and(|n| n <= b.data.len()))
            .ok_or_else(|| {
                b.err(
                    q + 1,
                    format!("parameter '{name}': dimensions {dims:?} exceed the file size"),
                )
            })?;
        q += 2 + nd;
        let raw = b.slice(
            q,
            count * elem,
            &format!("the values of parameter '{name}'"),
        )?;
        let data = match ty {
            -1 => ParamData::Char(raw.to_vec()),
            1 => ParamData::Byte(raw.to_vec()),
            2 => ParamData::Int(
                raw.chunks_exact(2)
                    .map(|c| proc_.i16([c[0], c[1]]))
                    .collect(),
            ),
            _ => ParamData::Float(
                raw.chunks_exact(4)
                    .map(|c| proc_.f32([c[0], c[1], c[2], c[3]]))
                    .collect(),
            ),
        };
        q += count * elem;
        // The description is optional in practice (some writers end a record early).
        let description = match b.data.get(q) {
            Some(&dlen) if q + 1 + dlen as usize <= b.data.len() => {
                String::from_utf8_lossy(&b.data[q + 1..q + 1 + dlen as usize])
                    .trim()
                    .to_string()
            }
            _ => String::new(),
        };
        Ok((
            next,
            off_pos,
            Item::Param(
                gid as u8,
                Parameter {
                    group: String::new(),
                    name,
                    description,
                    dims,
                    data,
                    locked,
                    offset: pos,
                },
            ),
        ))
    }
}
