//! `grasps.parquet`: the rows of `grasps.jsonl` as a Parquet table (cargo
//! feature `parquet`), for dataframe tools. The scalar fields are columns
//! of their own — `id`, `goal`, `rank`, `score`, `margin` (null when the
//! plan has none), the palm's `palm_x`, `palm_y`, `palm_z` (m) and
//! `palm_qw`, `palm_qx`, `palm_qy`, `palm_qz` — and the nested ones,
//! `joint_angles` and `contacts`, are their JSON text, as in
//! `grasps.jsonl`. Written with the parquet crate's column writers, in
//! memory, then atomically.

use std::sync::Arc;

use anyhow::Context;
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;
use serde_json::Value;

use crate::output::write_atomically;

const SCHEMA: &str = "message grasp {
    REQUIRED BYTE_ARRAY id (UTF8);
    REQUIRED BYTE_ARRAY goal (UTF8);
    REQUIRED INT64 rank;
    REQUIRED DOUBLE score;
    OPTIONAL DOUBLE margin;
    REQUIRED DOUBLE palm_x;
    REQUIRED DOUBLE palm_y;
    REQUIRED DOUBLE palm_z;
    REQUIRED DOUBLE palm_qw;
    REQUIRED DOUBLE palm_qx;
    REQUIRED DOUBLE palm_qy;
    REQUIRED DOUBLE palm_qz;
    REQUIRED BYTE_ARRAY joint_angles (UTF8);
    REQUIRED BYTE_ARRAY contacts (UTF8);
}";

/// One column's values.
enum Column {
    Text(Vec<ByteArray>),
    Int(Vec<i64>),
    Real(Vec<f64>),
    /// Values present, and a definition level per row (1 present, 0 null).
    Optional(Vec<f64>, Vec<i16>),
}

fn text(v: &Value) -> ByteArray {
    match v {
        Value::String(s) => ByteArray::from(s.as_str()),
        other => ByteArray::from(other.to_string().as_str()),
    }
}

fn number(v: &Value, what: &str) -> anyhow::Result<f64> {
    v.as_f64()
        .with_context(|| format!("grasps.parquet: {what} is not a number: {v}"))
}

/// The table's columns from the summary rows, in [`SCHEMA`]'s order.
fn columns(rows: &[Value]) -> anyhow::Result<Vec<Column>> {
    let mut texts: [Vec<ByteArray>; 2] = Default::default();
    let mut rank = Vec::new();
    let mut score = Vec::new();
    let (mut margin, mut defined) = (Vec::new(), Vec::new());
    let mut palm: [Vec<f64>; 7] = Default::default();
    let mut nested: [Vec<ByteArray>; 2] = Default::default();
    for r in rows {
        texts[0].push(text(&r["id"]));
        texts[1].push(text(&r["goal"]));
        rank.push(
            r["rank"]
                .as_i64()
                .context("grasps.parquet: a rank is not an integer")?,
        );
        score.push(number(&r["score"], "a score")?);
        match r["margin"].as_f64() {
            Some(m) => {
                margin.push(m);
                defined.push(1);
            }
            None => defined.push(0),
        }
        let pose = &r["palm_pose"];
        for k in 0..3 {
            palm[k].push(number(&pose["position"][k], "a palm position")?);
        }
        for k in 0..4 {
            palm[3 + k].push(number(&pose["quaternion"][k], "a palm quaternion")?);
        }
        nested[0].push(ByteArray::from(r["joint_angles"].to_string().as_str()));
        nested[1].push(ByteArray::from(r["contacts"].to_string().as_str()));
    }
    let [id, goal] = texts;
    let [joints, contacts] = nested;
    let mut out = vec![
        Column::Text(id),
        Column::Text(goal),
        Column::Int(rank),
        Column::Real(score),
        Column::Optional(margin, defined),
    ];
    out.extend(palm.into_iter().map(Column::Real));
    out.extend([Column::Text(joints), Column::Text(contacts)]);
    Ok(out)
}

/// Writes the summary rows of `grasps.jsonl` to `path` as Parquet.
pub(super) fn write_grasps(path: &std::path::Path, rows: &[Value]) -> anyhow::Result<()> {
    let what = || format!("writing {}", path.display());
    let schema = Arc::new(parse_message_type(SCHEMA).context("the Parquet schema")?);
    let props = Arc::new(WriterProperties::builder().build());
    let mut bytes = Vec::new();
    let mut writer = SerializedFileWriter::new(&mut bytes, schema, props).with_context(what)?;
    let mut group = writer.next_row_group().with_context(what)?;
    let mut cols = columns(rows)?.into_iter();
    while let Some(mut col) = group.next_column().with_context(what)? {
        let values = cols.next().context("grasps.parquet: a column too few")?;
        match values {
            Column::Text(v) => col.typed::<ByteArrayType>().write_batch(&v, None, None),
            Column::Int(v) => col.typed::<Int64Type>().write_batch(&v, None, None),
            Column::Real(v) => col.typed::<DoubleType>().write_batch(&v, None, None),
            Column::Optional(v, d) => col.typed::<DoubleType>().write_batch(&v, Some(&d), None),
        }
        .with_context(what)?;
        col.close().with_context(what)?;
    }
    group.close().with_context(what)?;
    writer.close().with_context(what)?;
    write_atomically(path, &bytes)
}
