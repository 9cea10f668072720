//! A config as TOML with comments: every field, above it its meaning and unit (the field's doc
//! comment, read at run time from the type's JSON schema), and options that are unset written
//! as a commented line `# field = …  (unset: …)`. The text parses back to the same config.
//!
//! Used by `soda config defaults` and `soda experiment --print-config`; any type that derives
//! `Serialize` and [`schemars::JsonSchema`] can be printed.
//!
//! Layout: in each table its values first, then its sub-tables (`[a.b]`), then its arrays of
//! tables (`[[a.c]]`), as TOML requires. Fields keep the order the type declares them in. An
//! enum's allowed values are listed under its comment, each with its own doc comment.

use schemars::JsonSchema;
use serde::Serialize;
use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};
use std::fmt::Write as _;

/// Comment lines are wrapped to this width.
const WIDTH: usize = 100;

/// Why a config could not be printed (a type the printer cannot show as TOML).
#[derive(Debug, thiserror::Error)]
pub enum PrintError {
    #[error("cannot print the config as TOML: {0}")]
    Serialize(String),
    #[error("cannot print the config as TOML: `{field}` {problem}")]
    Value { field: String, problem: String },
}

/// `value` as complete, commented TOML (see the module doc).
pub fn commented_toml<T: Serialize + JsonSchema>(value: &T) -> Result<String, PrintError> {
    let schema = schemars::schema_for!(T);
    let root = schema.as_value();
    // Through JSON text, whose fields are in declaration order, into an ordered tree.
    let json = serde_json::to_string(value).map_err(|e| PrintError::Serialize(e.to_string()))?;
    let node: Node = serde_json::from_str(&json).map_err(|e| PrintError::Serialize(e.to_string()))?;
    let Node::Table(fields) = node else {
        return Err(PrintError::Serialize("the config is not a table".into()));
    };
    let printer = Printer { defs: root.get("$defs").and_then(Value::as_object) };
    let mut out = String::new();
    if let Some(d) = printer.description(root) {
        comment(&mut out, &d);
    }
    printer.table(&mut out, &[], &fields, printer.resolve(root), true)?;
    Ok(out)
}

/// A serialised value with its fields in the order they were written (JSON objects in
/// `serde_json::Value` are sorted by key).
#[derive(Debug, Clone, PartialEq)]
enum Node {
    Null,
    Bool(bool),
    Int(i64),
    UInt(u64),
    Float(f64),
    Str(String),
    Array(Vec<Node>),
    Table(Vec<(String, Node)>),
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Node;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("any JSON value")
            }
            fn visit_unit<E: de::Error>(self) -> Result<Node, E> {
                Ok(Node::Null)
            }
            fn visit_none<E: de::Error>(self) -> Result<Node, E> {
                Ok(Node::Null)
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<Node, E> {
                Ok(Node::Bool(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Node, E> {
                Ok(Node::Int(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Node, E> {
                Ok(Node::UInt(v))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Node, E> {
                Ok(Node::Float(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Node, E> {
                Ok(Node::Str(v.to_owned()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Node, A::Error> {
                let mut v = Vec::new();
                while let Some(n) = seq.next_element()? {
                    v.push(n);
                }
                Ok(Node::Array(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
                let mut v = Vec::new();
                while let Some((k, n)) = map.next_entry::<String, Node>()? {
                    v.push((k, n));
                }
                Ok(Node::Table(v))
            }
        }
        d.deserialize_any(V)
    }
}

struct Printer<'s> {
    defs: Option<&'s Map<String, Value>>,
}

impl<'s> Printer<'s> {
    /// Follows `$ref`s, and an `Option`'s `anyOf [T, null]`, to the schema of the value itself.
    fn resolve(&self, s: &'s Value) -> &'s Value {
        if let Some(r) = s.get("$ref").and_then(Value::as_str)
            && let Some(target) = r.strip_prefix("#/$defs/").and_then(|n| self.defs?.get(n))
        {
            return self.resolve(target);
        }
        for key in ["anyOf", "oneOf"] {
            if let Some(alts) = s.get(key).and_then(Value::as_array) {
                let real: Vec<&Value> = alts.iter().filter(|a| !is_null(a)).collect();
                if real.len() == 1 && real.len() < alts.len() {
                    return self.resolve(real[0]);
                }
            }
        }
        s
    }

    /// The field's own doc comment, else its type's.
    fn description(&self, s: &'s Value) -> Option<String> {
        let own = s.get("description").and_then(Value::as_str).filter(|d| !d.trim().is_empty());
        let of_type = || self.resolve(s).get("description").and_then(Value::as_str);
        own.or_else(of_type).map(str::to_owned)
    }

    /// A struct: a schema with properties (not an enum).
    fn is_struct(&self, s: &'s Value) -> bool {
        let r = self.resolve(s);
        r.get("properties").is_some() && r.get("oneOf").is_none() && r.get("anyOf").is_none()
    }

    /// The allowed values of an enum, each with its doc comment: `"squared"`, `{ multiply = { d = … } }`.
    fn variants(&self, s: &'s Value) -> Vec<(String, Option<String>)> {
        let r = self.resolve(s);
        let mut out = Vec::new();
        if let Some(values) = r.get("enum").and_then(Value::as_array) {
            out.extend(values.iter().filter(|v| !v.is_null()).map(|v| (json_inline(v), None)));
        }
        let alts = r.get("oneOf").or_else(|| r.get("anyOf")).and_then(Value::as_array);
        for alt in alts.into_iter().flatten().filter(|a| !is_null(a)) {
            let desc = alt.get("description").and_then(Value::as_str).map(str::to_owned);
            let a = self.resolve(alt);
            if let Some(c) = a.get("const") {
                out.push((json_inline(c), desc));
            } else if let Some(values) = a.get("enum").and_then(Value::as_array) {
                out.extend(values.iter().map(|v| (json_inline(v), desc.clone())));
            } else if let Some(props) = a.get("properties").and_then(Value::as_object) {
                out.push((self.shape(props), desc));
            }
        }
        out
    }

    /// `{ key = { inner = … } }` for an enum variant that is a table.
    fn shape(&self, props: &'s Map<String, Value>) -> String {
        let parts: Vec<String> = props
            .iter()
            .map(|(k, v)| {
                let inner = self.resolve(v).get("properties").and_then(Value::as_object);
                match inner {
                    Some(p) => format!("{} = {}", key(k), self.shape(p)),
                    None => format!("{} = …", key(k)),
                }
            })
            .collect();
        format!("{{ {} }}", parts.join(", "))
    }

    /// An unset option's value to fill in: `…`, or the shape of a table or a list of tables.
    fn placeholder(&self, s: &'s Value) -> String {
        let r = self.resolve(s);
        if self.is_struct(r)
            && let Some(props) = r.get("properties").and_then(Value::as_object)
        {
            return self.shape(props);
        }
        if let Some(items) = r.get("items")
            && self.is_struct(items)
            && let Some(props) = self.resolve(items).get("properties").and_then(Value::as_object)
        {
            return format!("[{}]", self.shape(props));
        }
        "…".into()
    }

    /// What an unset option takes, in words.
    fn kind_words(&self, s: &'s Value) -> String {
        if !self.variants(s).is_empty() {
            return "one of the values above".into();
        }
        let r = self.resolve(s);
        let types: Vec<&str> = match r.get("type") {
            Some(Value::String(t)) => vec![t.as_str()],
            Some(Value::Array(ts)) => ts.iter().filter_map(Value::as_str).collect(),
            _ => Vec::new(),
        };
        match types.iter().find(|t| **t != "null") {
            Some(&"integer") => "a whole number".into(),
            Some(&"number") => "a number".into(),
            Some(&"boolean") => "true or false".into(),
            Some(&"string") => "a string".into(),
            Some(&"array") => "a list".into(),
            Some(&"object") => "a table".into(),
            _ => "a value".into(),
        }
    }

    /// Prints the fields of one table: values, then sub-tables, then arrays of tables.
    fn table(
        &self,
        out: &mut String,
        path: &[String],
        fields: &[(String, Node)],
        schema: &'s Value,
        with_comments: bool,
    ) -> Result<(), PrintError> {
        static NONE: Value = Value::Null;
        let props = schema.get("properties").and_then(Value::as_object);
        let prop = |name: &str| props.and_then(|p| p.get(name)).unwrap_or(&NONE);
        let mut tables = Vec::new();
        let mut arrays = Vec::new();
        for (name, node) in fields {
            let s = prop(name);
            match node {
                Node::Table(inner) if self.is_struct(s) => tables.push((name, inner, s)),
                Node::Array(items)
                    if !items.is_empty()
                        && items.iter().all(|i| matches!(i, Node::Table(_)))
                        && self.resolve(s).get("items").is_some_and(|i| self.is_struct(i)) =>
                {
                    arrays.push((name, items, s))
                }
                _ => self.leaf(out, path, name, Some(node), s, with_comments)?,
            }
        }
        // Fields the value left out (skipped when empty or unset) are unset options too.
        for (name, s) in props.into_iter().flatten() {
            if !fields.iter().any(|(n, _)| n == name) {
                self.leaf(out, path, name, None, s, with_comments)?;
            }
        }
        for (name, inner, s) in tables {
            let sub = joined(path, name);
            out.push('\n');
            if with_comments && let Some(d) = self.description(s) {
                comment(out, &d);
            }
            let _ = writeln!(out, "[{}]", dotted(&sub));
            self.table(out, &sub, inner, self.resolve(s), with_comments)?;
        }
        for (name, items, s) in arrays {
            let sub = joined(path, name);
            let item_schema = self.resolve(self.resolve(s).get("items").unwrap_or(s));
            for (i, item) in items.iter().enumerate() {
                let Node::Table(inner) = item else { continue };
                let first = with_comments && i == 0;
                out.push('\n');
                if first && let Some(d) = self.description(s) {
                    comment(out, &d);
                }
                let _ = writeln!(out, "[[{}]]", dotted(&sub));
                self.table(out, &sub, inner, item_schema, first)?;
            }
        }
        Ok(())
    }

    /// One `key = value` line (or a commented line for an unset option), with its comments.
    fn leaf(
        &self,
        out: &mut String,
        path: &[String],
        name: &str,
        node: Option<&Node>,
        s: &'s Value,
        with_comments: bool,
    ) -> Result<(), PrintError> {
        if with_comments {
            out.push('\n');
            if let Some(d) = self.description(s) {
                comment(out, &d);
            }
            let variants = self.variants(s);
            if !variants.is_empty() {
                comment(out, "One of:");
                for (label, desc) in variants {
                    match desc {
                        Some(d) => comment_item(out, &format!("{label}: {d}")),
                        None => comment_item(out, &label),
                    }
                }
            }
        }
        match node {
            Some(Node::Null) | None => {
                let shape = self.placeholder(s);
                let how = if shape == "…" {
                    format!("uncomment with {} to set it", self.kind_words(s))
                } else {
                    "fill in the values and uncomment to set it".to_owned()
                };
                let _ = writeln!(out, "# {} = {shape}  (unset: {how})", key(name));
            }
            Some(n) => {
                let v =
                    inline(n).map_err(|problem| PrintError::Value { field: dotted(&joined(path, name)), problem })?;
                let _ = writeln!(out, "{} = {v}", key(name));
            }
        }
        Ok(())
    }
}

fn is_null(s: &Value) -> bool {
    s.get("type").and_then(Value::as_str) == Some("null")
}

fn joined(path: &[String], name: &str) -> Vec<String> {
    let mut v = path.to_vec();
    v.push(name.to_owned());
    v
}

fn dotted(path: &[String]) -> String {
    path.iter().map(|k| key(k)).collect::<Vec<_>>().join(".")
}

/// A TOML key: bare when it can be, else quoted.
fn key(k: &str) -> String {
    if !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
        k.to_owned()
    } else {
        toml_string(k)
    }
}

fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_owned()).to_string()
}

/// A float as TOML writes it: always with a point or an exponent, so it reads back as a float.
fn toml_float(f: f64) -> String {
    if f.is_nan() {
        "nan".into()
    } else if f.is_infinite() {
        if f > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{f:?}")
    }
}

/// A value on one line: `0.25`, `"tmaze"`, `[3, 4]`, `{ subtract = { beta = 0.0005 } }`.
fn inline(n: &Node) -> Result<String, String> {
    Ok(match n {
        Node::Null => return Err("holds a null inside a list or table, which TOML cannot write".into()),
        Node::Bool(b) => b.to_string(),
        Node::Int(i) => i.to_string(),
        Node::UInt(u) => u.to_string(),
        Node::Float(f) => toml_float(*f),
        Node::Str(s) => toml_string(s),
        Node::Array(items) => {
            let v: Result<Vec<String>, String> = items.iter().map(inline).collect();
            format!("[{}]", v?.join(", "))
        }
        Node::Table(fields) if fields.is_empty() => "{}".into(),
        Node::Table(fields) => {
            let v: Result<Vec<String>, String> =
                fields.iter().map(|(k, n)| inline(n).map(|v| format!("{} = {v}", key(k)))).collect();
            format!("{{ {} }}", v?.join(", "))
        }
    })
}

/// A schema's JSON value (an enum's allowed value) as TOML.
fn json_inline(v: &Value) -> String {
    match v {
        Value::String(s) => toml_string(s),
        other => other.to_string(),
    }
}

/// A doc comment on one line.
fn flat(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A doc comment as `# ` lines: paragraphs reflowed to [`WIDTH`], kept apart by a `#` line.
fn comment(out: &mut String, text: &str) {
    let paragraphs: Vec<String> = text.split("\n\n").map(flat).filter(|p| !p.is_empty()).collect();
    for (i, p) in paragraphs.iter().enumerate() {
        if i > 0 {
            out.push_str("#\n");
        }
        wrap(out, "#", "#", p);
    }
}

/// One item of a list in a comment, `#   - text`, its further lines indented under the text.
fn comment_item(out: &mut String, text: &str) {
    wrap(out, "#   -", "#    ", &flat(text));
}

/// `text` word-wrapped to [`WIDTH`]: the first line after `first`, the others after `next`.
fn wrap(out: &mut String, first: &str, next: &str, text: &str) {
    let mut line = String::from(first);
    let mut empty = true;
    for word in text.split(' ').filter(|w| !w.is_empty()) {
        if !empty && line.chars().count() + 1 + word.chars().count() > WIDTH {
            out.push_str(&line);
            out.push('\n');
            line = String::from(next);
        }
        line.push(' ');
        line.push_str(word);
        empty = false;
    }
    out.push_str(&line);
    out.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{AgentConfig, GngParams, SimConfig};

    fn round_trip<T>(value: &T) -> String
    where
        T: Serialize + JsonSchema + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug,
    {
        let text = commented_toml(value).unwrap();
        let back: T = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(&back, value, "{text}");
        text
    }

    #[test]
    fn every_config_reads_back_as_itself() {
        round_trip(&SimConfig::default());
        round_trip(&SimConfig::aces());
        round_trip(&AgentConfig::default());
        round_trip(&AgentConfig::aces());
        round_trip(&GngParams::default());
        round_trip(&GngParams::soda_laser());
        round_trip(&GngParams { error_threshold: Some(0.5), ..GngParams::soda_laser() });
    }

    #[test]
    fn every_field_is_shown_with_its_doc_comment_and_unset_options_commented() {
        let text = round_trip(&SimConfig::default());
        assert!(text.contains("# tile_size = …  (unset: uncomment with a number to set it)"), "{text}");
        assert!(text.contains("# Radius of the robot's disc footprint, m."), "{text}");
        assert!(!text.contains("[sim]") && text.contains("[motor_noise]") && text.contains("[[laser.noise]]"));
        let text = round_trip(&AgentConfig::default());
        assert!(text.contains("# max_steps = …  (unset: uncomment with a whole number to set it)"), "{text}");
        assert!(text.contains("[hc.sarsa]") && text.contains("trace_decay = \"per_decision\""), "{text}");
        assert!(text.contains("#   - \"per_step\": `(λγ)^k`"), "the values of an enum, with their docs: {text}");
        let text = round_trip(&GngParams::soda_laser());
        assert!(text.contains("decay = { subtract = { beta = 0.0005 } }"), "{text}");
        assert!(text.contains("{ multiply = { d = … } }"), "{text}");
        assert!(text.contains("# error_threshold = …"), "{text}");
        // Every key line has a comment line above it.
        let lines: Vec<&str> = text.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            if !l.starts_with('#') && !l.is_empty() {
                assert!(i > 0 && lines[i - 1].starts_with('#'), "no comment above `{l}`:\n{text}");
            }
        }
    }

    #[test]
    fn comments_wrap_and_keep_paragraphs() {
        let mut s = String::new();
        comment(&mut s, &format!("{}\n\nsecond", "word ".repeat(40)));
        assert!(s.lines().all(|l| l.chars().count() <= WIDTH && l.starts_with('#')), "{s}");
        assert!(s.contains("\n#\n# second\n"), "{s}");
        let mut s = String::new();
        comment_item(&mut s, &"word ".repeat(40));
        let lines: Vec<&str> = s.lines().collect();
        assert!(lines.len() > 1 && lines[0].starts_with("#   - word") && lines[1].starts_with("#     word"), "{s}");
    }

    #[test]
    fn floats_read_back_as_floats() {
        for f in [20.0, 0.1, 1e-4, 1e-12, 1e21, -3.5] {
            let v: toml::Table = toml::from_str(&format!("x = {}", toml_float(f))).unwrap();
            assert_eq!(v["x"].as_float(), Some(f));
        }
    }
}
