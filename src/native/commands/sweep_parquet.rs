//! A sweep's rows as Parquet (`casimir sweep --format parquet`, `casimir
//! merge part-*.parquet --out sweep.parquet`): the CSV's ten columns with
//! their types (the parameter and the fractions `DOUBLE`, `count` and
//! `index` `INT64`, the texts `UTF8`, `median_t_settle` and `error`
//! nullable), uncompressed, one row group per shard, through the `parquet`
//! crate's column writers (no Arrow: the columns are few and flat).
//!
//! The rows travel as the CSV's fields (text): a number is written as the
//! shortest text that reads back to the same double, so CSV ↔ Parquet is
//! lossless, and `merge` checks Parquet parts with the CSV's rules.

use std::sync::Arc;

use parquet::basic::Repetition;
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::Field;
use parquet::schema::types::Type;

/// The columns after the parameter's, in order (the CSV's too).
pub(crate) const COLUMNS: [&str; 9] = [
    "fate",
    "count",
    "fraction",
    "certified",
    "median_t_settle",
    "error",
    "index",
    "shard",
    "sweep",
];

fn schema(parameter: &str) -> parquet::errors::Result<Type> {
    use parquet::basic::{LogicalType, Type as Physical};
    let column = |name: &str, physical: Physical, repetition: Repetition| {
        let b = Type::primitive_type_builder(name, physical).with_repetition(repetition);
        let b = if physical == Physical::BYTE_ARRAY {
            b.with_logical_type(Some(LogicalType::String))
        } else {
            b
        };
        b.build().map(Arc::new)
    };
    use Physical::{BYTE_ARRAY, DOUBLE, INT64};
    const REQUIRED: Repetition = Repetition::REQUIRED;
    const OPTIONAL: Repetition = Repetition::OPTIONAL;
    let fields = vec![
        column(parameter, DOUBLE, REQUIRED)?,
        column("fate", BYTE_ARRAY, REQUIRED)?,
        column("count", INT64, REQUIRED)?,
        column("fraction", DOUBLE, REQUIRED)?,
        column("certified", DOUBLE, REQUIRED)?,
        column("median_t_settle", DOUBLE, OPTIONAL)?,
        column("error", BYTE_ARRAY, OPTIONAL)?,
        column("index", INT64, REQUIRED)?,
        column("shard", BYTE_ARRAY, REQUIRED)?,
        column("sweep", BYTE_ARRAY, REQUIRED)?,
    ];
    Type::group_type_builder("sweep")
        .with_fields(fields)
        .build()
}

/// The Parquet file of `groups` (each a row group: the CSV fields of its
/// rows, ten a row) for a sweep of `parameter`.
///
/// # Errors
/// A field that does not parse as its column's type, or the writer's error.
pub fn write(parameter: &str, groups: &[Vec<Vec<String>>]) -> Result<Vec<u8>, String> {
    let fail = |e: parquet::errors::ParquetError| format!("writing Parquet: {e}");
    let schema = Arc::new(schema(parameter).map_err(fail)?);
    let props = Arc::new(WriterProperties::builder().build());
    let mut writer = SerializedFileWriter::new(Vec::new(), schema, props).map_err(fail)?;
    for rows in groups {
        let mut group = writer.next_row_group().map_err(fail)?;
        let mut c = 0;
        while let Some(mut column) = group.next_column().map_err(fail)? {
            let texts: Vec<&str> = rows.iter().map(|r| r[c].as_str()).collect();
            let number = |t: &str| -> Result<f64, String> {
                t.parse()
                    .map_err(|_| format!("'{t}' in column {c} is not a number"))
            };
            let whole = |t: &str| -> Result<i64, String> {
                t.parse()
                    .map_err(|_| format!("'{t}' in column {c} is not a whole number"))
            };
            match c {
                0 | 3 | 4 => {
                    let v: Vec<f64> = texts.iter().map(|t| number(t)).collect::<Result<_, _>>()?;
                    column
                        .typed::<DoubleType>()
                        .write_batch(&v, None, None)
                        .map_err(fail)?;
                }
                5 => {
                    let present: Vec<i16> =
                        texts.iter().map(|t| i16::from(!t.is_empty())).collect();
                    let v: Vec<f64> = texts
                        .iter()
                        .filter(|t| !t.is_empty())
                        .map(|t| number(t))
                        .collect::<Result<_, _>>()?;
                    column
                        .typed::<DoubleType>()
                        .write_batch(&v, Some(&present), None)
                        .map_err(fail)?;
                }
                2 | 7 => {
                    let v: Vec<i64> = texts.iter().map(|t| whole(t)).collect::<Result<_, _>>()?;
                    column
                        .typed::<Int64Type>()
                        .write_batch(&v, None, None)
                        .map_err(fail)?;
                }
                6 => {
                    let present: Vec<i16> =
                        texts.iter().map(|t| i16::from(!t.is_empty())).collect();
                    let v: Vec<ByteArray> = texts
                        .iter()
                        .filter(|t| !t.is_empty())
                        .map(|t| ByteArray::from(*t))
                        .collect();
                    column
                        .typed::<ByteArrayType>()
                        .write_batch(&v, Some(&present), None)
                        .map_err(fail)?;
                }
                _ => {
                    let v: Vec<ByteArray> = texts.iter().map(|t| ByteArray::from(*t)).collect();
                    column
                        .typed::<ByteArrayType>()
                        .write_batch(&v, None, None)
                        .map_err(fail)?;
                }
            }
            column.close().map_err(fail)?;
            c += 1;
        }
        group.close().map_err(fail)?;
    }
    writer.into_inner().map_err(fail)
}

/// A Parquet part: its parameter's name and its rows as the CSV's fields.
///
/// # Errors
/// A file that is not a sweep's Parquet (its columns differ), or the
/// reader's error.
pub fn read(path: &std::path::Path) -> Result<(String, Vec<Vec<String>>), String> {
    let reader =
        SerializedFileReader::try_from(path).map_err(|e| format!("not a Parquet file ({e})"))?;
    let fields = reader.metadata().file_metadata().schema().get_fields();
    let names: Vec<&str> = fields.iter().map(|f| f.name()).collect();
    if names.len() != 10 || names[1..] != COLUMNS {
        return Err(format!(
            "not the Parquet of casimir sweep (its columns are {})",
            names.join(", ")
        ));
    }
    let parameter = names[0].to_owned();
    let mut rows = Vec::new();
    for row in reader.get_row_iter(None).map_err(|e| e.to_string())? {
        let row = row.map_err(|e| e.to_string())?;
        let texts: Vec<String> = row
            .get_column_iter()
            .map(|(_, f)| match f {
                Field::Null => String::new(),
                Field::Double(v) => v.to_string(),
                Field::Long(v) => v.to_string(),
                Field::Str(s) => s.clone(),
                other => other.to_string(),
            })
            .collect();
        rows.push(texts);
    }
    Ok((parameter, rows))
}
