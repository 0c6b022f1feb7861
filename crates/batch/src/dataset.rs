//! Dataset tables: every per-trial CSV table gathered into one long table.
//!
//! `(DIR/trials/<id>/<table>.csv for the succeeded trials, in manifest order) =>
//! (DIR/dataset/<table>.csv, DIR/dataset/<table>.parquet)`: columns `trial`, `subject`, then the
//! union of the trials' columns in first-seen order (absent → empty / null); rows in manifest
//! order, then the trial's own row order (time). The CSV fields are the trials' bytes; a
//! Parquet column is DOUBLE when every non-empty field of it parses as a number, else UTF-8.
//! Two passes over the files (columns and types, then rows). The rows are gathered in blocks of
//! at most [`BLOCK_VALUES`] values (rows × columns); a full block is appended, column by column,
//! to a spill file beside the table, and a row group of up to [`ROW_GROUP_VALUES`] values is
//! written from the spill file one column at a time (Parquet stores a row group column after
//! column, the trials give it row after row). So the memory is one block and one column
//! segment whatever the number of trials or the width of a table, and the row groups are large:
//! the Parquet writer keeps every row group's metadata until the file closes (about 600 bytes
//! per column chunk), which with one row group per block grew with the number of trials.
//! Dictionary encoding only for the `trial` and `subject` columns (a dictionary of the measured
//! numbers would be as large as the numbers, and is held in memory while a column chunk is
//! written).
//!
//! `gait_cycles_mean.csv` of the trials (if any) is also averaged: per subject and over all
//! trials, at each key (its text columns and `percent`), each quantity's mean, SD (n − 1) and
//! n over the trials (a trial's `<q>_mean` is its value of `q`; its `_sd` / `_n` are not used).
//! The whole folder is written beside `DIR/dataset` and renamed into place.

use parquet::basic::{LogicalType, Repetition, Type as PhysicalType};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Values (rows × columns, `trial` and `subject` included) held in memory at a time, at most:
/// 512 Ki values, about 5 MB of column buffers (doubles and definition levels), reserved once
/// per table and reused. With [`BLOCK_ROWS`] this is the fixed memory budget of a table.
pub const BLOCK_VALUES: usize = 1 << 19;
/// Rows per block, at most: a narrow table (six columns) would otherwise buffer 65 Ki rows of
/// `trial` and `subject` text (32 bytes a row each).
pub const BLOCK_ROWS: usize = 4096;
/// Values per Parquet row group, at most (16 Mi: 128 MB of doubles, the row-group size Spark
/// and Hive write); a row group is whole blocks, written from the spill file, so its size
/// costs disk (the spill file: about its uncompressed size), not memory.
pub const ROW_GROUP_VALUES: usize = 1 << 24;
/// Rows per Parquet row group, at most (arrow-rs' and pyarrow's default).
pub const ROW_GROUP_ROWS: usize = 1 << 20;

fn io(p: &Path) -> impl Fn(std::io::Error) -> String + '_ {
    move |e| format!("{}: {e}", p.display())
}

/// The CSV tables a trial's summary.json lists.
fn trial_tables(dir: &Path) -> Result<Vec<String>, String> {
    let p = dir.join("summary.json");
    let text = std::fs::read_to_string(&p).map_err(io(&p))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))?;
    Ok(v["files"].as_array().map(|a| a.iter().filter_map(|f| f.as_str()).filter(|f| f.ends_with(".csv") && !f.contains('/')).map(String::from).collect()).unwrap_or_default())
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Write `DIR/dataset/` for `trials` (`(id, subject)`, manifest order) on `threads` threads
/// (one table each at a time); returns the tables.
pub fn write_dataset(out: &Path, trials: &[(&str, &str)], threads: usize) -> Result<Vec<String>, String> {
    let tmp = out.join(".dataset.tmp");
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(io(&tmp))?;
    }
    std::fs::create_dir_all(&tmp).map_err(io(&tmp))?;
    // The tables' names, and per trial which of them it wrote (indices: a batch's trials write
    // the same dozen names, which are not copied per trial).
    let mut names: Vec<String> = Vec::new();
    let mut per_trial: Vec<Vec<u16>> = Vec::with_capacity(trials.len());
    for (id, _) in trials {
        let t = trial_tables(&out.join("trials").join(id))?;
        let mut has = Vec::with_capacity(t.len());
        for n in t {
            let k = names.iter().position(|m| *m == n).unwrap_or_else(|| {
                names.push(n);
                names.len() - 1
            });
            has.push(u16::try_from(k).map_err(|_| format!("{}: more than 65,535 different tables", out.display()))?);
        }
        per_trial.push(has);
    }
    // The tables are independent: `threads` of them are gathered at a time (each with its own
    // fixed buffers), largest first; the list of what was written keeps the tables' order.
    let files_of = |j: usize| -> Vec<(usize, PathBuf)> {
        let j = j as u16;
        per_trial.iter().enumerate().filter(|(_, t)| t.contains(&j)).map(|(k, _)| (k, out.join("trials").join(trials[k].0).join(&names[j as usize]))).collect()
    };
    let mut order: Vec<(u64, usize)> = (0..names.len()).map(|j| (files_of(j).iter().map(|(_, p)| std::fs::metadata(p).map_or(0, |m| m.len())).sum::<u64>(), j)).collect();
    order.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: std::sync::Mutex<Vec<Option<Result<(), String>>>> = std::sync::Mutex::new(vec![None; names.len()]);
    let work = || loop {
        let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let Some(&(_, j)) = order.get(k) else { break };
        let name = &names[j];
        let files = files_of(j);
        let r = gather(&tmp, name, trials, &files).and_then(|_| if name == "gait_cycles_mean.csv" { gait_means(&tmp, trials, &files) } else { Ok(()) });
        let failed = r.is_err();
        results.lock().unwrap_or_else(|e| e.into_inner())[j] = Some(r);
        if failed {
            // the others stop at their next table
            next.store(order.len(), std::sync::atomic::Ordering::Relaxed);
        }
    };
    std::thread::scope(|s| {
        for _ in 1..threads.clamp(1, names.len().max(1)) {
            s.spawn(work);
        }
        work();
    });
    let results = results.into_inner().unwrap_or_else(|e| e.into_inner());
    if let Some(Some(Err(e))) = results.iter().find(|r| matches!(r, Some(Err(_)))) {
        return Err(e.clone());
    }
    let mut written = Vec::new();
    for (name, r) in names.iter().zip(&results) {
        if r.is_none() {
            return Err(format!("{}: dataset table {name} was not written", out.display()));
        }
        written.push(name.clone());
        if name == "gait_cycles_mean.csv" {
            written.push("gait_cycles_mean_by_subject.csv".into());
            written.push("gait_cycles_mean_all.csv".into());
        }
    }
    let dst = out.join("dataset");
    if dst.exists() {
        std::fs::remove_dir_all(&dst).map_err(io(&dst))?;
    }
    std::fs::rename(&tmp, &dst).map_err(io(&dst))?;
    Ok(written)
}

/// A per-trial CSV into `text` (cleared; its capacity is reused from file to file, so reading
/// thousands of files makes no new allocation once it holds the largest), each row checked to
/// have the header's width.
fn read_csv(p: &Path, text: &mut String) -> Result<(), String> {
    use std::io::Read;
    text.clear();
    std::fs::File::open(p).and_then(|mut f| f.read_to_string(text)).map_err(io(p))?;
    let mut lines = text.lines();
    let width = lines.next().unwrap_or("").split(',').count();
    for (k, line) in lines.enumerate() {
        let w = line.split(',').count();
        if w != width {
            return Err(format!("{}, line {}: {w} fields, expected {width} as in its header", p.display(), k + 2));
        }
    }
    Ok(())
}

/// The header line of CSV text.
fn header_of(text: &str) -> &str {
    text.lines().next().unwrap_or("")
}

/// Byte offset of `inner` (a slice of `outer`) in `outer`.
fn offset_in(outer: &str, inner: &str) -> usize {
    inner.as_ptr() as usize - outer.as_ptr() as usize
}

enum Col {
    Num(Vec<f64>, Vec<i16>),
    Text(Vec<ByteArray>, Vec<i16>),
}

impl Col {
    /// Empty, capacity kept.
    fn clear(&mut self) {
        match self {
            Col::Num(v, d) => {
                v.clear();
                d.clear();
            }
            Col::Text(v, d) => {
                v.clear();
                d.clear();
            }
        }
    }
}

fn gather(dir: &Path, name: &str, trials: &[(&str, &str)], files: &[(usize, PathBuf)]) -> Result<(), String> {
    // Pass 1: columns and types. The trials of a batch mostly share a header: the column
    // indices of a header are worked out when it differs from the previous file's.
    let mut cols: Vec<String> = Vec::new();
    let mut numeric: Vec<bool> = Vec::new();
    let mut text = String::new();
    let mut last_header = String::new();
    let mut idx: Vec<usize> = Vec::new();
    for (n, (_, p)) in files.iter().enumerate() {
        read_csv(p, &mut text)?;
        let header = header_of(&text);
        if n == 0 || header != last_header {
            idx.clear();
            for h in header.split(',') {
                idx.push(cols.iter().position(|c| c == h).unwrap_or_else(|| {
                    cols.push(h.to_string());
                    numeric.push(true);
                    cols.len() - 1
                }));
            }
            last_header.clear();
            last_header.push_str(header);
        }
        for line in text.lines().skip(1) {
            for (j, f) in line.split(',').enumerate() {
                if numeric[idx[j]] && !f.is_empty() && f.parse::<f64>().is_err() {
                    numeric[idx[j]] = false;
                }
            }
        }
    }
    let stem = name.trim_end_matches(".csv");
    // Parquet schema: trial, subject (required text), then the columns (optional).
    let text_type = |n: &str, rep: Repetition| Type::primitive_type_builder(n, PhysicalType::BYTE_ARRAY).with_repetition(rep).with_logical_type(Some(LogicalType::String)).build();
    let mut fields = vec![Arc::new(text_type("trial", Repetition::REQUIRED).map_err(|e| e.to_string())?), Arc::new(text_type("subject", Repetition::REQUIRED).map_err(|e| e.to_string())?)];
    for (c, &num) in cols.iter().zip(&numeric) {
        let t = if num { Type::primitive_type_builder(c, PhysicalType::DOUBLE).with_repetition(Repetition::OPTIONAL).build() } else { text_type(c, Repetition::OPTIONAL) };
        fields.push(Arc::new(t.map_err(|e| format!("{name}, column '{c}': {e}"))?));
    }
    let schema = Arc::new(Type::group_type_builder("schema").with_fields(fields).build().map_err(|e| e.to_string())?);
    let pq_path = dir.join(format!("{stem}.parquet"));
    let pq_file = std::fs::File::create(&pq_path).map_err(io(&pq_path))?;
    let props = Arc::new(
        WriterProperties::builder()
            .set_created_by(format!("myodyn {}", env!("CARGO_PKG_VERSION")))
            .set_dictionary_enabled(false)
            // Chunk statistics (min/max: what readers' row-group filters use) for `trial` and
            // `subject` only, and no page index: the writer holds every row group's metadata
            // until the file closes, and statistics, level histograms and page indexes of all
            // measured columns made it grow with the number of trials (bench/batch/README.md).
            .set_statistics_enabled(parquet::file::properties::EnabledStatistics::None)
            .set_column_statistics_enabled(parquet::schema::types::ColumnPath::from("trial"), parquet::file::properties::EnabledStatistics::Chunk)
            .set_column_statistics_enabled(parquet::schema::types::ColumnPath::from("subject"), parquet::file::properties::EnabledStatistics::Chunk)
            .set_offset_index_disabled(true)
            // No dictionary for `trial` / `subject` either: a dictionary-encoded column chunk
            // keeps all its pages in memory until it closes, so the dataset pass grew with the
            // number of trials (release binary, 1000 vs 100 trials: 1.12 → 1.05 of peak RSS);
            // the ids written plainly make the files ~10 % larger.
            .build(),
    );
    let rows_per_block = (BLOCK_VALUES / (cols.len() + 2)).clamp(1, BLOCK_ROWS);
    let blocks_per_group = ((ROW_GROUP_VALUES / (cols.len() + 2)).clamp(1, ROW_GROUP_ROWS) / rows_per_block).max(1);
    let mut pq = SerializedFileWriter::new(std::io::BufWriter::new(pq_file), schema, props).map_err(|e| format!("{}: {e}", pq_path.display()))?;
    let csv_path = dir.join(name);
    let mut csv = std::io::BufWriter::new(std::fs::File::create(&csv_path).map_err(io(&csv_path))?);
    let mut head = String::from("trial,subject");
    for c in &cols {
        head.push(',');
        head.push_str(c);
    }
    head.push('\n');
    csv.write_all(head.as_bytes()).map_err(io(&csv_path))?;
    // The block's buffers, reserved once (cleared, never shrunk, by `Spill`).
    let cap = rows_per_block;
    let mut spill = Spill::new(dir.join(format!(".{stem}.spill")));
    let mut buf: Vec<Col> = numeric.iter().map(|&n| if n { Col::Num(Vec::with_capacity(cap), Vec::with_capacity(cap)) } else { Col::Text(Vec::with_capacity(cap), Vec::with_capacity(cap)) }).collect();
    let mut trial_col: Vec<ByteArray> = Vec::with_capacity(cap);
    let mut subject_col: Vec<ByteArray> = Vec::with_capacity(cap);
    // Pass 2: rows. The row's fields in table order, as byte ranges of `text`.
    let mut fields_of_row: Vec<Option<(usize, usize)>> = vec![None; cols.len()];
    let mut row = String::new();
    for (n, (k, p)) in files.iter().enumerate() {
        let (id, subject) = trials[*k];
        read_csv(p, &mut text)?;
        let header = header_of(&text);
        if n == 0 || header != last_header {
            idx.clear();
            idx.extend(header.split(',').map(|h| cols.iter().position(|c| c == h).expect("pass 1 saw this column")));
            last_header.clear();
            last_header.push_str(header);
        }
        let prefix = format!("{},{}", csv_field(id), csv_field(subject));
        // One buffer per trial, shared by its rows (a ByteArray clone is a reference count).
        let (id_bytes, subject_bytes) = (ByteArray::from(id), ByteArray::from(subject));
        let text = text.as_str();
        let field = |r: Option<(usize, usize)>| r.map(|(a, b)| &text[a..b]);
        for line in text.lines().skip(1) {
            fields_of_row.iter_mut().for_each(|f| *f = None);
            for (j, f) in line.split(',').enumerate() {
                let a = offset_in(text, f);
                fields_of_row[idx[j]] = Some((a, a + f.len()));
            }
            row.clear();
            row.push_str(&prefix);
            for &f in &fields_of_row {
                row.push(',');
                row.push_str(field(f).unwrap_or(""));
            }
            row.push('\n');
            csv.write_all(row.as_bytes()).map_err(io(&csv_path))?;
            trial_col.push(id_bytes.clone());
            subject_col.push(subject_bytes.clone());
            for (c, &f) in buf.iter_mut().zip(&fields_of_row) {
                let f = field(f).filter(|s| !s.is_empty());
                match (c, f) {
                    (Col::Num(v, d), Some(s)) => {
                        v.push(s.parse().expect("pass 1 found this column numeric"));
                        d.push(1);
                    }
                    (Col::Text(v, d), Some(s)) => {
                        v.push(ByteArray::from(s));
                        d.push(1);
                    }
                    (Col::Num(_, d), None) | (Col::Text(_, d), None) => d.push(0),
                }
            }
            if trial_col.len() >= rows_per_block {
                if spill.blocks.len() + 1 >= blocks_per_group {
                    spill.write_group(&mut pq, &mut trial_col, &mut subject_col, &mut buf).map_err(|e| format!("{}: {e}", pq_path.display()))?;
                } else {
                    spill.append(&mut trial_col, &mut subject_col, &mut buf)?;
                }
            }
        }
    }
    if !trial_col.is_empty() || !spill.blocks.is_empty() {
        spill.write_group(&mut pq, &mut trial_col, &mut subject_col, &mut buf).map_err(|e| format!("{}: {e}", pq_path.display()))?;
    }
    spill.remove()?;
    pq.close().map_err(|e| format!("{}: {e}", pq_path.display()))?;
    csv.flush().map_err(io(&csv_path))?;
    Ok(())
}

/// One column's part of a spilled block: where it is in the spill file, its bytes, and how
/// many definition levels (rows) and values it has.
#[derive(Clone, Copy)]
struct Segment {
    offset: u64,
    len: usize,
    levels: usize,
    values: usize,
}

/// The blocks of the row group being gathered, spilled column by column: block k's column c is
/// `blocks[k][c]` (c = 0 `trial`, 1 `subject`, then the table's columns). A segment is the
/// column's definition levels (i16 LE, optional columns only), then its values (f64 LE, or u32
/// LE length and bytes).
struct Spill {
    path: PathBuf,
    file: Option<std::fs::File>,
    end: u64,
    blocks: Vec<Vec<Segment>>,
    bytes: Vec<u8>,
}

fn text_bytes(v: &[ByteArray], out: &mut Vec<u8>) {
    for b in v {
        out.extend_from_slice(&(b.len() as u32).to_le_bytes());
        out.extend_from_slice(b.data());
    }
}

/// `n` text values from `bytes` into `out`; a value equal to the one before shares its buffer
/// (the `trial` and `subject` columns repeat one value for all of a trial's rows).
fn text_values(mut bytes: &[u8], n: usize, out: &mut Vec<ByteArray>) -> Result<(), String> {
    out.clear();
    for _ in 0..n {
        let (len, rest) = bytes.split_first_chunk::<4>().ok_or("spill file: truncated text value")?;
        let len = u32::from_le_bytes(*len) as usize;
        let (v, rest) = rest.split_at_checked(len).ok_or("spill file: truncated text value")?;
        match out.last() {
            Some(prev) if prev.data() == v => {
                let p = prev.clone();
                out.push(p);
            }
            _ => out.push(ByteArray::from(v.to_vec())),
        }
        bytes = rest;
    }
    Ok(())
}

fn levels_of(bytes: &[u8], n: usize, out: &mut Vec<i16>) {
    out.clear();
    out.extend(bytes[..2 * n].chunks_exact(2).map(|c| i16::from_le_bytes([c[0], c[1]])));
}

impl Spill {
    fn new(path: PathBuf) -> Spill {
        Spill { path, file: None, end: 0, blocks: Vec::new(), bytes: Vec::new() }
    }

    /// Write `self.bytes` (one column of a block: `levels` rows, `values` values) at the end.
    fn put(&mut self, levels: usize, values: usize) -> Result<Segment, String> {
        if self.file.is_none() {
            let f = std::fs::OpenOptions::new().read(true).write(true).create(true).truncate(true).open(&self.path).map_err(io(&self.path))?;
            self.file = Some(f);
        }
        let f = self.file.as_mut().expect("opened above");
        f.write_all(&self.bytes).map_err(io(&self.path))?;
        let seg = Segment { offset: self.end, len: self.bytes.len(), levels, values };
        self.end += self.bytes.len() as u64;
        Ok(seg)
    }

    /// Append the block in the buffers to the spill file and clear the buffers.
    fn append(&mut self, trial: &mut Vec<ByteArray>, subject: &mut Vec<ByteArray>, cols: &mut [Col]) -> Result<(), String> {
        let mut segs = Vec::with_capacity(cols.len() + 2);
        for t in [&mut *trial, &mut *subject] {
            self.bytes.clear();
            text_bytes(t, &mut self.bytes);
            segs.push(self.put(t.len(), t.len())?);
            t.clear();
        }
        for c in cols.iter_mut() {
            self.bytes.clear();
            let (levels, values) = match c {
                Col::Num(v, d) => {
                    d.iter().for_each(|l| self.bytes.extend_from_slice(&l.to_le_bytes()));
                    v.iter().for_each(|x| self.bytes.extend_from_slice(&x.to_le_bytes()));
                    (d.len(), v.len())
                }
                Col::Text(v, d) => {
                    d.iter().for_each(|l| self.bytes.extend_from_slice(&l.to_le_bytes()));
                    text_bytes(v, &mut self.bytes);
                    (d.len(), v.len())
                }
            };
            segs.push(self.put(levels, values)?);
            c.clear();
        }
        self.blocks.push(segs);
        Ok(())
    }

    fn read(&mut self, seg: Segment) -> Result<(), String> {
        use std::io::{Read, Seek, SeekFrom};
        let f = self.file.as_mut().ok_or("spill file: not open")?;
        f.seek(SeekFrom::Start(seg.offset)).map_err(io(&self.path))?;
        self.bytes.resize(seg.len, 0);
        f.read_exact(&mut self.bytes).map_err(io(&self.path))
    }

    /// Write one row group: the spilled blocks, then the block in the buffers; then clear both.
    fn write_group<W: Write + Send>(&mut self, pq: &mut SerializedFileWriter<W>, trial: &mut Vec<ByteArray>, subject: &mut Vec<ByteArray>, cols: &mut [Col]) -> Result<(), String> {
        let pe = |e: parquet::errors::ParquetError| e.to_string();
        if let Some(f) = self.file.as_mut() {
            f.flush().map_err(io(&self.path))?;
        }
        let (mut sv, mut sd, mut sb): (Vec<f64>, Vec<i16>, Vec<ByteArray>) = (Vec::new(), Vec::new(), Vec::new());
        let mut rg = pq.next_row_group().map_err(pe)?;
        let mut k = 0;
        while let Some(mut w) = rg.next_column().map_err(pe)? {
            for b in 0..self.blocks.len() {
                let seg = self.blocks[b][k];
                self.read(seg)?;
                let required = k < 2;
                let lev = if required { 0 } else { 2 * seg.levels };
                if !required {
                    levels_of(&self.bytes, seg.levels, &mut sd);
                }
                let vals = &self.bytes[lev..];
                let def = if required { None } else { Some(&sd[..]) };
                if k >= 2 && matches!(cols[k - 2], Col::Num(..)) {
                    sv.clear();
                    sv.extend(vals[..8 * seg.values].chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))));
                    w.typed::<DoubleType>().write_batch(&sv, def, None).map_err(pe)?;
                } else {
                    text_values(vals, seg.values, &mut sb)?;
                    w.typed::<ByteArrayType>().write_batch(&sb, def, None).map_err(pe)?;
                }
            }
            match k {
                0 => {
                    w.typed::<ByteArrayType>().write_batch(trial, None, None).map_err(pe)?;
                }
                1 => {
                    w.typed::<ByteArrayType>().write_batch(subject, None, None).map_err(pe)?;
                }
                _ => match &cols[k - 2] {
                    Col::Num(v, d) => {
                        w.typed::<DoubleType>().write_batch(v, Some(d), None).map_err(pe)?;
                    }
                    Col::Text(v, d) => {
                        w.typed::<ByteArrayType>().write_batch(v, Some(d), None).map_err(pe)?;
                    }
                },
            }
            w.close().map_err(pe)?;
            k += 1;
        }
        rg.close().map_err(pe)?;
        trial.clear();
        subject.clear();
        cols.iter_mut().for_each(Col::clear);
        self.blocks.clear();
        if let Some(f) = self.file.as_mut() {
            use std::io::{Seek, SeekFrom};
            f.set_len(0).map_err(io(&self.path))?;
            f.seek(SeekFrom::Start(0)).map_err(io(&self.path))?;
        }
        self.end = 0;
        Ok(())
    }

    fn remove(&mut self) -> Result<(), String> {
        if self.file.take().is_some() {
            std::fs::remove_file(&self.path).map_err(io(&self.path))?;
        }
        Ok(())
    }
}

#[derive(Default, Clone, Copy)]
struct Acc {
    n: u64,
    mean: f64,
    m2: f64,
}

impl Acc {
    /// Welford's update.
    fn add(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }
}

/// The keys, quantities and subjects of the gait-cycle means, in first-seen order.
#[derive(Default)]
struct MeanLayout {
    key_names: Vec<String>,
    keys: Vec<Vec<String>>,
    key_index: HashMap<Vec<String>, usize>,
    quantities: Vec<String>,
}

/// `(one trial's gait_cycles_mean.csv) => f(key, quantity, value)` for each finite value, in
/// row order, then column order. Keys: text columns and `percent`; quantities: `<q>_mean` (or
/// any other numeric column that is not a `_sd` / `_n` of a `_mean`). With `grow`, unseen keys
/// and quantities are added to `layout`; without, the layout is complete (a first pass made it).
fn mean_values(p: &Path, text: &mut String, layout: &mut MeanLayout, grow: bool, mut f: impl FnMut(usize, usize, f64)) -> Result<(), String> {
    read_csv(p, text)?;
    let header: Vec<&str> = header_of(text).split(',').collect();
    let width = header.len();
    // the fields, row after row (read_csv checked every row's width)
    let cells: Vec<&str> = text.lines().skip(1).flat_map(|l| l.split(',')).collect();
    let rows = || cells.chunks_exact(width.max(1));
    let is_num = |j: usize| rows().all(|r| r[j].is_empty() || r[j].parse::<f64>().is_ok());
    let mut key_cols = Vec::new();
    let mut q_cols: Vec<(usize, &str)> = Vec::new();
    for (j, &h) in header.iter().enumerate() {
        if h == "percent" || !is_num(j) {
            key_cols.push(j);
        } else if let Some(base) = h.strip_suffix("_mean") {
            q_cols.push((j, base));
        } else if [("_sd", 3), ("_n", 2)].iter().any(|(s, l)| h.ends_with(s) && header.contains(&format!("{}_mean", &h[..h.len() - l]).as_str())) {
        } else {
            q_cols.push((j, h));
        }
    }
    if !grow {
        // the first pass checked the key columns
    } else if layout.key_names.is_empty() {
        layout.key_names = key_cols.iter().map(|&j| header[j].to_string()).collect();
    } else if key_cols.len() != layout.key_names.len() || key_cols.iter().zip(&layout.key_names).any(|(&j, n)| header[j] != *n) {
        let kn: Vec<&str> = key_cols.iter().map(|&j| header[j]).collect();
        return Err(format!("{}: key columns {:?}, expected {:?} as in the first trial's", p.display(), kn, layout.key_names));
    }
    // the quantity index of each q column
    let mut qi = Vec::with_capacity(q_cols.len());
    for (_, q) in &q_cols {
        qi.push(match layout.quantities.iter().position(|x| x == q) {
            Some(i) => i,
            None if grow => {
                layout.quantities.push(q.to_string());
                layout.quantities.len() - 1
            }
            None => return Err(format!("{}: column {q}_mean appeared while the file was read", p.display())),
        });
    }
    let mut key: Vec<String> = Vec::with_capacity(key_cols.len());
    for r in rows() {
        key.clear();
        key.extend(key_cols.iter().map(|&j| r[j].to_string()));
        let ki = match layout.key_index.get(&key) {
            Some(&k) => k,
            None if grow => {
                layout.keys.push(key.clone());
                layout.key_index.insert(key.clone(), layout.keys.len() - 1);
                layout.keys.len() - 1
            }
            None => return Err(format!("{}: key {key:?} appeared while the file was read", p.display())),
        };
        for ((j, _), &q) in q_cols.iter().zip(&qi) {
            let Ok(x) = r[*j].parse::<f64>() else { continue };
            if x.is_finite() {
                f(ki, q, x);
            }
        }
    }
    Ok(())
}

fn fmt_acc(a: &Acc) -> String {
    if a.n == 0 {
        return ",,0".into();
    }
    let sd = if a.n > 1 { format!("{}", (a.m2 / (a.n - 1) as f64).sqrt()) } else { String::new() };
    format!("{},{sd},{}", a.mean, a.n)
}

/// `(gait_cycles_mean.csv of the trials) => (…_by_subject.csv, …_all.csv)`.
///
/// One pass over the files finds the keys, quantities and subjects and accumulates the mean
/// over all trials; then one pass per subject over that subject's files accumulates its means
/// and writes its lines. So the memory is one subject's and the overall accumulators (keys ×
/// quantities each), whatever the number of trials or subjects (a map of every subject's
/// accumulators took 3 MB at 100 trials and 6 MB at 3,000: the largest allocation of the
/// dataset pass). The values reach each accumulator in the same order as in one pass.
fn gait_means(dir: &Path, trials: &[(&str, &str)], files: &[(usize, PathBuf)]) -> Result<(), String> {
    let mut layout = MeanLayout::default();
    let mut text = String::new();
    let mut groups: Vec<&str> = Vec::new();
    let mut group_of: Vec<u32> = Vec::with_capacity(files.len());
    // acc_all[key][quantity], grown as keys and quantities appear
    let mut acc_all: Vec<Vec<Acc>> = Vec::new();
    for (k, p) in files {
        let subject = trials[*k].1;
        let g = groups.iter().position(|s| *s == subject).unwrap_or_else(|| {
            groups.push(subject);
            groups.len() - 1
        });
        group_of.push(u32::try_from(g).map_err(|_| format!("{}: more than 2^32 subjects", p.display()))?);
        mean_values(p, &mut text, &mut layout, true, |ki, qi, x| {
            if acc_all.len() <= ki {
                acc_all.resize_with(ki + 1, Vec::new);
            }
            let row = &mut acc_all[ki];
            if row.len() <= qi {
                row.resize(qi + 1, Acc::default());
            }
            row[qi].add(x);
        })?;
    }
    let (nk, nq) = (layout.keys.len(), layout.quantities.len());
    let mut head = layout.key_names.join(",");
    for q in &layout.quantities {
        head.push_str(&format!(",{q}_mean,{q}_sd,{q}_n"));
    }
    let none = Acc::default();
    let p = dir.join("gait_cycles_mean_by_subject.csv");
    let mut by_subject = std::io::BufWriter::new(std::fs::File::create(&p).map_err(io(&p))?);
    by_subject.write_all(format!("subject,{head}\n").as_bytes()).map_err(io(&p))?;
    let mut acc: Vec<Acc> = vec![Acc::default(); nk * nq];
    let mut line = String::new();
    for (gi, s) in groups.iter().enumerate() {
        acc.iter_mut().for_each(|a| *a = Acc::default());
        for ((_, f), _) in files.iter().zip(&group_of).filter(|(_, g)| **g as usize == gi) {
            mean_values(f, &mut text, &mut layout, false, |ki, qi, x| acc[ki * nq + qi].add(x))?;
        }
        for (ki, key) in layout.keys.iter().enumerate() {
            line.clear();
            line.push_str(&csv_field(s));
            for k in key {
                line.push(',');
                line.push_str(k);
            }
            for a in &acc[ki * nq..(ki + 1) * nq] {
                line.push(',');
                line.push_str(&fmt_acc(a));
            }
            line.push('\n');
            by_subject.write_all(line.as_bytes()).map_err(io(&p))?;
        }
    }
    by_subject.flush().map_err(io(&p))?;
    let mut all = format!("{head}\n");
    for (ki, key) in layout.keys.iter().enumerate() {
        all.push_str(&key.join(","));
        for qi in 0..nq {
            all.push(',');
            all.push_str(&fmt_acc(acc_all.get(ki).and_then(|r| r.get(qi)).unwrap_or(&none)));
        }
        all.push('\n');
    }
    let p = dir.join("gait_cycles_mean_all.csv");
    std::fs::write(&p, all).map_err(io(&p))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;

    fn write(dir: &Path, rel: &str, text: &str) -> PathBuf {
        let p = dir.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, text).unwrap();
        p
    }

    /// More rows than a block: blocks go through the spill file, and the table reads back
    /// row for row (values, empty fields as nulls, a text column, the trial column).
    #[test]
    fn a_table_larger_than_a_block_reads_back_from_its_row_groups() {
        let d = tempfile::tempdir().unwrap();
        let n = 3000; // rows per trial; three trials: more than two blocks of BLOCK_ROWS
        let mut files = Vec::new();
        let trials = [("t0", "s0"), ("t1", "s1"), ("t2", "s0")];
        for (k, (id, _)) in trials.iter().enumerate() {
            let mut t = String::from(if k == 1 { "x,label,time\n" } else { "time,x,label\n" });
            for r in 0..n {
                let x = if r % 7 == 3 { String::new() } else { format!("{}", (k * n + r) as f64 * 0.5) };
                let label = if r % 5 == 0 { String::new() } else { format!("L{}", r % 3) };
                if k == 1 {
                    t.push_str(&format!("{x},{label},{r}\n"));
                } else {
                    t.push_str(&format!("{r},{x},{label}\n"));
                }
            }
            files.push((k, write(d.path(), &format!("{id}/tab.csv"), &t)));
        }
        let out = d.path().join("out");
        std::fs::create_dir_all(&out).unwrap();
        gather(&out, "tab.csv", &trials, &files).unwrap();
        assert!(!out.join(".tab.spill").exists(), "the spill file is removed");
        let csv = std::fs::read_to_string(out.join("tab.csv")).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "trial,subject,time,x,label");
        assert_eq!(lines.len(), 1 + 3 * n);
        let r = SerializedFileReader::new(std::fs::File::open(out.join("tab.parquet")).unwrap()).unwrap();
        assert_eq!(r.metadata().file_metadata().num_rows(), (3 * n) as i64);
        assert_eq!(r.metadata().num_row_groups(), 1, "one row group: blocks are gathered, not written one by one");
        for (i, row) in r.get_row_iter(None).unwrap().enumerate() {
            let row = row.unwrap();
            let (k, rr) = (i / n, i % n);
            assert_eq!(row.get_string(0).unwrap(), trials[k].0);
            assert_eq!(row.get_string(1).unwrap(), trials[k].1);
            assert_eq!(row.get_double(2).unwrap(), rr as f64);
            if rr % 7 == 3 {
                assert!(row.get_double(3).is_err(), "row {i}: an empty field is null");
            } else {
                assert_eq!(row.get_double(3).unwrap(), (k * n + rr) as f64 * 0.5, "row {i}");
            }
            if rr % 5 == 0 {
                assert!(row.get_string(4).is_err(), "row {i}: an empty field is null");
            } else {
                assert_eq!(row.get_string(4).unwrap(), &format!("L{}", rr % 3));
            }
            // and the CSV row says the same
            let f: Vec<&str> = lines[1 + i].split(',').collect();
            assert_eq!(f[0], trials[k].0);
            assert_eq!(f[2], rr.to_string());
        }
    }

    /// Gait-cycle means per subject (subjects interleaved in the manifest) and over all
    /// trials, against values worked by hand; a missing value leaves n smaller.
    #[test]
    fn gait_means_per_subject_and_over_all_trials() {
        let d = tempfile::tempdir().unwrap();
        let head = "side,percent,a_mean,a_sd,a_n,b_mean,b_sd,b_n\n";
        let rows = [
            // trial, its rows (side, percent, a, b)
            ("t0", "s1", [("right", 0, "1", "10"), ("right", 1, "2", "20")]),
            ("t1", "s2", [("right", 0, "5", "50"), ("right", 1, "6", "")]),
            ("t2", "s1", [("right", 0, "3", "30"), ("right", 1, "4", "40")]),
        ];
        let mut files = Vec::new();
        let mut trials = Vec::new();
        for (k, (id, subj, rs)) in rows.iter().enumerate() {
            let mut t = head.to_string();
            for (side, pc, a, b) in rs {
                t.push_str(&format!("{side},{pc},{a},0.1,1,{b},0.2,1\n"));
            }
            files.push((k, write(d.path(), &format!("{id}/gait_cycles_mean.csv"), &t)));
            trials.push((*id, *subj));
        }
        let out = d.path().join("out");
        std::fs::create_dir_all(&out).unwrap();
        gait_means(&out, &trials, &files).unwrap();
        let by = std::fs::read_to_string(out.join("gait_cycles_mean_by_subject.csv")).unwrap();
        let sd = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
        };
        let expect_by = format!(
            "subject,side,percent,a_mean,a_sd,a_n,b_mean,b_sd,b_n\n\
             s1,right,0,2,{},2,20,{},2\n\
             s1,right,1,3,{},2,30,{},2\n\
             s2,right,0,5,,1,50,,1\n\
             s2,right,1,6,,1,,,0\n",
            sd(&[1.0, 3.0]),
            sd(&[10.0, 30.0]),
            sd(&[2.0, 4.0]),
            sd(&[20.0, 40.0])
        );
        assert_eq!(by, expect_by);
        let all = std::fs::read_to_string(out.join("gait_cycles_mean_all.csv")).unwrap();
        let expect_all = format!("side,percent,a_mean,a_sd,a_n,b_mean,b_sd,b_n\nright,0,3,{},3,30,{},3\nright,1,4,{},3,30,{},2\n", sd(&[1.0, 5.0, 3.0]), sd(&[10.0, 50.0, 30.0]), sd(&[2.0, 6.0, 4.0]), sd(&[20.0, 40.0]));
        assert_eq!(all, expect_all);
    }
}
