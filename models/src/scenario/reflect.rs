//! The shape of the scenario schema as serde sees it: every struct with its fields, every enum
//! with its variants and their forms, read by driving the schema's own `Deserialize` impls with
//! a tracing deserializer (no hand-kept list). Used for the hints of syntax errors (the
//! expected form of a variant and the list of variants), by `idcfd check --explain`, and by the
//! test that keeps docs/scenario.md complete.
//!
//! How it traces: a struct hands its field names to `deserialize_struct`, an enum its variant
//! names to `deserialize_enum`; the tracer records them and answers with a value of every field
//! (a sequence of one element, `Some`, the number 1), choosing a variant of each enum not yet
//! seen. The root is traced again until a pass sees no new variant (at most [`PASSES_MAX`]).
//! A `RealSpec` or `IdSpec` (a number or a distribution) is read as the number: their
//! distribution forms are documented with them.

use std::collections::BTreeMap;

use serde::de::{self, DeserializeSeed, Visitor};

use super::schema::ScenarioFile;

/// Most passes over the root: each sees at least one variant not seen before.
const PASSES_MAX: usize = 200;

/// Deepest nesting traced (the schema is not recursive; this bounds a mistake).
const DEPTH_MAX: usize = 32;

/// How a variant is written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum VariantForm {
    /// `Name`.
    Unit,
    /// `Name(value)`.
    Newtype,
    /// `Name(a, b, ...)`, with this many elements.
    Tuple(usize),
    /// `Name(field: value, ...)`.
    Struct(Vec<&'static str>),
}

/// The schema: structs by serde name, enums by serde name with their variants in order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Schema {
    /// Struct name (`Enum::Variant` for a struct variant) → field names in declaration order.
    pub structs: BTreeMap<String, Vec<&'static str>>,
    /// Enum name → (variant name, its form) in declaration order (a form is known once traced).
    pub enums: BTreeMap<&'static str, Vec<(&'static str, Option<VariantForm>)>>,
}

impl Schema {
    /// The schema of a scenario file.
    pub fn of_scenario() -> Schema {
        let mut t = Tracer::default();
        for _ in 0..PASSES_MAX {
            let seen = |t: &Tracer| t.chosen.values().flatten().filter(|n| **n > 0).count();
            let before = seen(&t);
            let _ = ScenarioFile::deserialize_traced(&mut t);
            let all_seen = t.chosen.values().all(|c| c.iter().all(|n| *n > 0));
            if seen(&t) == before && all_seen {
                break;
            }
        }
        t.schema
    }

    /// How variant `name` of enum `of` is written, such as `HardOver(force_n: …)`.
    pub fn variant_form(&self, of: &str, name: &str) -> Option<String> {
        let (_, form) = self.enums.get(of)?.iter().find(|(n, _)| *n == name)?;
        Some(match form.as_ref()? {
            VariantForm::Unit => name.to_owned(),
            VariantForm::Newtype => format!("{name}(…)"),
            VariantForm::Tuple(n) => format!("{name}({})", vec!["…"; *n].join(", ")),
            VariantForm::Struct(fields) => {
                let f: Vec<String> = fields.iter().map(|f| format!("{f}: …")).collect();
                format!("{name}({})", f.join(", "))
            }
        })
    }

    /// The enums that have a variant called `name`.
    pub fn enums_with_variant(&self, name: &str) -> Vec<&'static str> {
        self.enums.iter().filter(|(_, v)| v.iter().any(|(n, _)| *n == name)).map(|(e, _)| *e).collect()
    }

    /// The hint for a syntax error inside variant `name`: its form and its enum's other
    /// variants; `None` if no enum of the schema has such a variant.
    pub fn variant_hint(&self, name: &str) -> Option<String> {
        let enums = self.enums_with_variant(name);
        if enums.is_empty() {
            return None;
        }
        let parts: Vec<String> = enums
            .iter()
            .map(|e| {
                let forms: Vec<String> =
                    self.enums[e].iter().filter_map(|(v, _)| self.variant_form(e, v)).collect();
                let form = match self.enums[e].iter().find(|(v, _)| *v == name).and_then(|(_, f)| f.as_ref())
                {
                    Some(VariantForm::Unit) => {
                        format!("`{name}` is a unit variant, written `{name}` without parentheses")
                    }
                    Some(VariantForm::Struct(_)) => format!(
                        "`{name}` is written `{}`, naming its fields",
                        self.variant_form(e, name).unwrap_or_else(|| name.to_owned())
                    ),
                    _ => format!(
                        "`{name}` is written `{}`",
                        self.variant_form(e, name).unwrap_or_else(|| name.to_owned())
                    ),
                };
                format!("{form}; the variants of {e}: {}", forms.join(", "))
            })
            .collect();
        Some(parts.join("; or "))
    }
}

/// The hint added to a syntax error at (`line`, `col`) (1-based) inside the parentheses of a
/// schema variant, or on its name: how the variant is written and its enum's variants. The
/// parser's own message there names the token it met (`Expected comma`, a raw identifier), not
/// the form it wanted.
pub(crate) fn syntax_hint(text: &str, line: usize, col: usize) -> Option<String> {
    let start = text.split('\n').take(line.checked_sub(1)?).map(|l| l.len() + 1).sum::<usize>();
    let here = text.get(start..)?.split('\n').next()?;
    let at = start + here.char_indices().nth(col.saturating_sub(1)).map_or(here.len(), |(b, _)| b);
    let bytes = text.as_bytes();
    let is_ident = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    let ident_ending_at = |end: usize| {
        let mut i = end;
        while i > 0 && is_ident(bytes[i - 1]) {
            i -= 1;
        }
        (i < end && bytes[i].is_ascii_uppercase()).then(|| &text[i..end])
    };
    // On the name itself: the identifier that starts at or runs through the position.
    let mut end = at;
    while end < bytes.len() && is_ident(bytes[end]) {
        end += 1;
    }
    let mut name = ident_ending_at(end).filter(|_| end > at || (at > 0 && is_ident(bytes[at - 1])));
    if name.is_none() {
        // Inside its parentheses, at the first token: the name before the open parenthesis.
        let mut i = at.min(bytes.len());
        while i > 0 {
            i -= 1;
            match bytes[i] {
                // Only at the variant's first token: an error further into a long struct
                // variant (`Airships(...)`) is about that field, not about the variant's form.
                b'(' if text.get(i + 1..at).is_none_or(|between| !between.trim().is_empty()) => break,
                b'(' => {
                    let mut j = i;
                    while j > 0 && bytes[j - 1].is_ascii_whitespace() {
                        j -= 1;
                    }
                    name = ident_ending_at(j);
                    break;
                }
                b')' | b'[' | b']' | b',' | b':' => break,
                _ => {}
            }
        }
    }
    Schema::of_scenario().variant_hint(name?)
}

impl ScenarioFile {
    fn deserialize_traced(t: &mut Tracer) -> Result<ScenarioFile, Stop> {
        <ScenarioFile as de::Deserialize>::deserialize(Trace { t, depth: 0 })
    }
}

/// The state of a trace: what was seen, which variant of each enum was chosen so far.
#[derive(Default)]
struct Tracer {
    schema: Schema,
    chosen: BTreeMap<&'static str, Vec<usize>>,
}

impl Tracer {
    /// The next variant of enum `name` to trace: the one chosen least often (the first of those
    /// not chosen yet, else the last of the least chosen), so that every pass after the first
    /// few still goes down every variant in turn and reaches the enums nested in them.
    fn choose(&mut self, name: &'static str, variants: &'static [&'static str]) -> usize {
        self.schema.enums.entry(name).or_insert_with(|| variants.iter().map(|v| (*v, None)).collect());
        let counts = self.chosen.entry(name).or_insert_with(|| vec![0; variants.len()]);
        let least = counts.iter().copied().min().unwrap_or(0);
        let i = if least == 0 {
            counts.iter().position(|n| *n == 0).unwrap_or(0)
        } else {
            counts.iter().rposition(|n| *n == least).unwrap_or(0)
        };
        if let Some(n) = counts.get_mut(i) {
            *n += 1;
        }
        i
    }

    fn form(&mut self, name: &'static str, variant: usize, form: VariantForm) {
        if let Some(v) = self.schema.enums.get_mut(name).and_then(|v| v.get_mut(variant)) {
            v.1 = Some(form);
        }
    }
}

/// Why a trace stopped early (it never should on the schema).
#[derive(Debug)]
struct Stop(String);

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Stop {}

impl de::Error for Stop {
    fn custom<T: std::fmt::Display>(msg: T) -> Stop {
        Stop(msg.to_string())
    }
}

/// The tracing deserializer at one place of the schema.
struct Trace<'a> {
    t: &'a mut Tracer,
    depth: usize,
}

impl<'a> Trace<'a> {
    /// The tracer and the depth one level down.
    fn down(self) -> Result<(&'a mut Tracer, usize), Stop> {
        if self.depth >= DEPTH_MAX {
            return Err(Stop("the schema nests deeper than the tracer follows".into()));
        }
        Ok((self.t, self.depth + 1))
    }
}

impl<'de> de::Deserializer<'de> for Trace<'_> {
    type Error = Stop;

    // Every number is 1: valid for every integer and float type of the schema.
    fn deserialize_any<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_u64(1)
    }
    fn deserialize_u8<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_u64(1)
    }
    fn deserialize_u16<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_u64(1)
    }
    fn deserialize_u32<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_u64(1)
    }
    fn deserialize_u64<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_u64(1)
    }
    fn deserialize_i8<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_u64(1)
    }
    fn deserialize_i16<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_u64(1)
    }
    fn deserialize_i32<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_u64(1)
    }
    fn deserialize_i64<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_u64(1)
    }
    fn deserialize_f32<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_u64(1)
    }
    fn deserialize_f64<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_u64(1)
    }
    fn deserialize_bool<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_bool(false)
    }
    fn deserialize_char<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_char('x')
    }
    fn deserialize_str<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_str("x")
    }
    fn deserialize_string<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_str("x")
    }
    fn deserialize_bytes<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_bytes(b"x")
    }
    fn deserialize_byte_buf<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_bytes(b"x")
    }
    fn deserialize_option<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        let (t, depth) = self.down()?;
        v.visit_some(Trace { t, depth })
    }
    fn deserialize_unit<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_unit()
    }
    fn deserialize_unit_struct<V: Visitor<'de>>(self, _: &'static str, v: V) -> Result<V::Value, Stop> {
        v.visit_unit()
    }
    fn deserialize_newtype_struct<V: Visitor<'de>>(self, _: &'static str, v: V) -> Result<V::Value, Stop> {
        let (t, depth) = self.down()?;
        v.visit_newtype_struct(Trace { t, depth })
    }
    fn deserialize_seq<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        let (t, depth) = self.down()?;
        v.visit_seq(Seq { t, depth, left: 1 })
    }
    fn deserialize_tuple<V: Visitor<'de>>(self, len: usize, v: V) -> Result<V::Value, Stop> {
        let (t, depth) = self.down()?;
        v.visit_seq(Seq { t, depth, left: len })
    }
    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        len: usize,
        v: V,
    ) -> Result<V::Value, Stop> {
        self.deserialize_tuple(len, v)
    }
    fn deserialize_map<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        let (t, depth) = self.down()?;
        v.visit_map(Fields { t, depth, fields: &["x"], next: 0 })
    }
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        fields: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, Stop> {
        let (t, depth) = self.down()?;
        t.schema.structs.insert(name.to_owned(), fields.to_vec());
        v.visit_map(Fields { t, depth, fields, next: 0 })
    }
    fn deserialize_enum<V: Visitor<'de>>(
        self,
        name: &'static str,
        variants: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, Stop> {
        let (t, depth) = self.down()?;
        let index = t.choose(name, variants);
        v.visit_enum(Enum { t, depth, name, index })
    }
    fn deserialize_identifier<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_str("x")
    }
    fn deserialize_ignored_any<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Stop> {
        v.visit_unit()
    }
}

/// A sequence or tuple of `left` traced elements.
struct Seq<'a> {
    t: &'a mut Tracer,
    depth: usize,
    left: usize,
}

impl<'de> de::SeqAccess<'de> for Seq<'_> {
    type Error = Stop;
    fn next_element_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Result<Option<T::Value>, Stop> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(Trace { t: self.t, depth: self.depth }).map(Some)
    }
}

/// A struct's fields (or a map's one key), each with a traced value.
struct Fields<'a> {
    t: &'a mut Tracer,
    depth: usize,
    fields: &'static [&'static str],
    next: usize,
}

impl<'de> de::MapAccess<'de> for Fields<'_> {
    type Error = Stop;
    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, Stop> {
        let Some(f) = self.fields.get(self.next) else { return Ok(None) };
        self.next += 1;
        seed.deserialize(de::value::StrDeserializer::<Stop>::new(f)).map(Some)
    }
    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, Stop> {
        seed.deserialize(Trace { t: self.t, depth: self.depth })
    }
}

/// One chosen variant of an enum.
struct Enum<'a> {
    t: &'a mut Tracer,
    depth: usize,
    name: &'static str,
    index: usize,
}

impl<'de, 'a> de::EnumAccess<'de> for Enum<'a> {
    type Error = Stop;
    type Variant = Enum<'a>;
    fn variant_seed<V: DeserializeSeed<'de>>(self, seed: V) -> Result<(V::Value, Enum<'a>), Stop> {
        let v = seed.deserialize(de::value::U32Deserializer::<Stop>::new(self.index as u32))?;
        Ok((v, self))
    }
}

impl<'de> de::VariantAccess<'de> for Enum<'_> {
    type Error = Stop;
    fn unit_variant(self) -> Result<(), Stop> {
        self.t.form(self.name, self.index, VariantForm::Unit);
        Ok(())
    }
    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, seed: T) -> Result<T::Value, Stop> {
        self.t.form(self.name, self.index, VariantForm::Newtype);
        seed.deserialize(Trace { t: self.t, depth: self.depth })
    }
    fn tuple_variant<V: Visitor<'de>>(self, len: usize, v: V) -> Result<V::Value, Stop> {
        self.t.form(self.name, self.index, VariantForm::Tuple(len));
        v.visit_seq(Seq { t: self.t, depth: self.depth, left: len })
    }
    fn struct_variant<V: Visitor<'de>>(
        self,
        fields: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, Stop> {
        self.t.form(self.name, self.index, VariantForm::Struct(fields.to_vec()));
        let key = format!("{}::{}", self.name, self.t.schema.enums[self.name][self.index].0);
        self.t.schema.structs.insert(key, fields.to_vec());
        v.visit_map(Fields { t: self.t, depth: self.depth, fields, next: 0 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_trace_sees_every_section_and_every_variant_with_its_form() {
        let s = Schema::of_scenario();
        assert_eq!(s.structs["ScenarioFile"], ["name", "seed", "duration_s", "world"]);
        assert!(s.structs["DafdSettings"].contains(&"threshold_m"));
        assert!(s.structs["FaultKindSpec::HardOverRamp"].contains(&"ramp_s"));
        for (e, variants) in &s.enums {
            for (v, form) in variants {
                assert!(form.is_some(), "variant {e}::{v} not traced");
            }
        }
        assert_eq!(
            s.variant_form("FaultKindSpec", "LossOfEffectiveness").unwrap(),
            "LossOfEffectiveness(factor: …)"
        );
        assert_eq!(s.variant_form("FaultKindSpec", "Float").unwrap(), "Float");
        let hint = s.variant_hint("LossOfEffectiveness").unwrap();
        assert!(hint.contains("LockInPlace, HardOver(force_n: …)"), "{hint}");
    }
}
