//! Values a scenario may give as a distribution, drawn per seed at assembly: `RealSpec` (a
//! number, `Uniform(lo, hi)` or `OneOf([a, b, ...])`) and `IdSpec` (an id or `OneOf([ids])`).
//!
//! Syntax: a plain number stays a plain number (`onset_s: 240.0`); a distribution is an
//! externally tagged enum variant (`onset_s: Uniform(120.0, 560.0)`, `vehicle: OneOf([2, 3])`).
//! serde's `untagged` is not used (house rule): the value is read as RON text
//! ([`ron::value::RawValue`]), which is a number if it parses as one and otherwise must parse as
//! the tagged enum, so an unknown variant or a wrong shape is still a positioned error naming the
//! variants. Serializing writes the same syntax back: a number, or the tagged variant. From a
//! self-describing format (the JSON through which `idcfd sweep` sets fields) the value is read as
//! itself: a number, or the externally tagged one-key map.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A real number, or a distribution it is drawn from per seed.
#[derive(Clone, Debug, PartialEq)]
pub enum RealSpec {
    /// A fixed value (written as a plain number).
    Value(f64),
    /// Uniform on [lo, hi) (written `Uniform(lo, hi)`).
    Uniform(f64, f64),
    /// One of the listed values, each equally likely (written `OneOf([a, b, ...])`).
    OneOf(Vec<f64>),
}

/// An id, or a list of ids one of which is drawn per seed.
#[derive(Clone, Debug, PartialEq)]
pub enum IdSpec {
    /// A fixed id (written as a plain number).
    Value(u32),
    /// One of the listed ids, each equally likely (written `OneOf([2, 3, ...])`).
    OneOf(Vec<u32>),
}

/// The tagged part of [`RealSpec`], as written.
#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields, rename = "Distribution")]
enum RealDistribution {
    Uniform(f64, f64),
    OneOf(Vec<f64>),
}

/// The tagged part of [`IdSpec`], as written.
#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields, rename = "IdDistribution")]
enum IdDistribution {
    OneOf(Vec<u32>),
}

/// ron's token for its raw-value newtype: asked for a newtype struct of this name, ron's
/// deserializer hands over the value's RON text (`ron::value::RawValue` does the same; ron is
/// pinned to an exact version, and the RON tests of this module fail if the token changes).
const RON_RAW_VALUE_TOKEN: &str = "$ron::private::RawValue";

/// Reads a number (`N`) or a tagged distribution (`T`) from any deserializer: from RON through the
/// value's raw text (ron's own `deserialize_any` would drop the variant's name), from a
/// self-describing format such as the JSON that `idcfd sweep` edits through the value itself (a
/// number, or a one-key map `{"Uniform": [lo, hi]}`, serde's externally tagged form).
struct NumberOr<N, T> {
    what: &'static str,
    kinds: core::marker::PhantomData<(N, T)>,
}

/// What [`NumberOr`] read: RON text still to be parsed (ron discards a visitor's own error on its
/// raw-value path, so the text is parsed after the visit, where the error can say what it is), or
/// the value of a self-describing format.
enum Read<N, T> {
    Ron(String),
    Value(Result<N, T>),
}

impl<N: serde::de::DeserializeOwned, T: serde::de::DeserializeOwned> NumberOr<N, T> {
    fn ron<E: serde::de::Error>(&self, text: &str) -> Result<Result<N, T>, E> {
        let raw = ron::value::RawValue::from_ron(text).map_err(|e| E::custom(e.code))?;
        if let Ok(n) = raw.into_rust::<N>() {
            return Ok(Ok(n));
        }
        raw.into_rust::<T>()
            .map(Err)
            .map_err(|e| E::custom(format!("expected {}, got `{}`: {}", self.what, raw.get_ron(), e.code)))
    }
}

impl<'de, N: serde::de::DeserializeOwned, T: serde::de::DeserializeOwned> serde::de::Visitor<'de>
    for NumberOr<N, T>
{
    type Value = Read<N, T>;

    fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.what)
    }

    fn visit_str<E: serde::de::Error>(self, text: &str) -> Result<Self::Value, E> {
        Ok(Read::Ron(text.to_owned()))
    }

    fn visit_newtype_struct<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }

    fn visit_f64<E: serde::de::Error>(self, x: f64) -> Result<Self::Value, E> {
        N::deserialize(serde::de::value::F64Deserializer::<E>::new(x)).map(|n| Read::Value(Ok(n)))
    }

    fn visit_u64<E: serde::de::Error>(self, x: u64) -> Result<Self::Value, E> {
        N::deserialize(serde::de::value::U64Deserializer::<E>::new(x)).map(|n| Read::Value(Ok(n)))
    }

    fn visit_i64<E: serde::de::Error>(self, x: i64) -> Result<Self::Value, E> {
        N::deserialize(serde::de::value::I64Deserializer::<E>::new(x)).map(|n| Read::Value(Ok(n)))
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
        T::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(|t| Read::Value(Err(t)))
    }
}

/// The number or the distribution a value holds.
fn read<'de, D, N, T>(d: D, what: &'static str) -> Result<Result<N, T>, D::Error>
where
    D: Deserializer<'de>,
    N: serde::de::DeserializeOwned,
    T: serde::de::DeserializeOwned,
{
    let reader = NumberOr { what, kinds: core::marker::PhantomData };
    match d.deserialize_newtype_struct(
        RON_RAW_VALUE_TOKEN,
        NumberOr { what, kinds: core::marker::PhantomData },
    )? {
        Read::Ron(text) => reader.ron::<D::Error>(&text),
        Read::Value(v) => Ok(v),
    }
}

impl<'de> Deserialize<'de> for RealSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<RealSpec, D::Error> {
        Ok(match read::<D, f64, RealDistribution>(d, "a number, Uniform(lo, hi) or OneOf([...])")? {
            Ok(x) => RealSpec::Value(x),
            Err(RealDistribution::Uniform(lo, hi)) => RealSpec::Uniform(lo, hi),
            Err(RealDistribution::OneOf(xs)) => RealSpec::OneOf(xs),
        })
    }
}

impl Serialize for RealSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            RealSpec::Value(x) => s.serialize_f64(*x),
            RealSpec::Uniform(lo, hi) => RealDistribution::Uniform(*lo, *hi).serialize(s),
            RealSpec::OneOf(xs) => RealDistribution::OneOf(xs.clone()).serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for IdSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<IdSpec, D::Error> {
        Ok(match read::<D, u32, IdDistribution>(d, "an id or OneOf([ids])")? {
            Ok(id) => IdSpec::Value(id),
            Err(IdDistribution::OneOf(ids)) => IdSpec::OneOf(ids),
        })
    }
}

impl Serialize for IdSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            IdSpec::Value(id) => s.serialize_u32(*id),
            IdSpec::OneOf(ids) => IdDistribution::OneOf(ids.clone()).serialize(s),
        }
    }
}

/// The hint added to a syntax error where the text holds a distribution on a field that takes
/// none, if it does.
pub(crate) fn misplaced_hint(text: &str, line: usize, col: usize) -> Option<&'static str> {
    let at = text.lines().nth(line.checked_sub(1)?)?;
    let rest = at.get(col.saturating_sub(1)..)?.trim_start_matches(|c: char| c.is_whitespace() || c == ':');
    (rest.starts_with("Uniform(") || rest.starts_with("OneOf("))
        .then_some("a distribution is allowed only on a fault's vehicle, onset_s and the numbers of its kind")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize, Serialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Probe {
        x: RealSpec,
        id: IdSpec,
        #[serde(default)]
        opt: Option<RealSpec>,
    }

    fn parse(text: &str) -> Result<Probe, String> {
        ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str(text)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn a_plain_number_and_each_distribution_parse() {
        let p = parse("(x: 240.0, id: 2)").unwrap();
        assert_eq!((p.x, p.id, p.opt), (RealSpec::Value(240.0), IdSpec::Value(2), None));
        let p = parse("(x: Uniform(120.0, 560.0), id: OneOf([2, 3]), opt: OneOf([1.5, 2]))").unwrap();
        assert_eq!(p.x, RealSpec::Uniform(120.0, 560.0));
        assert_eq!(p.id, IdSpec::OneOf(vec![2, 3]));
        assert_eq!(p.opt, Some(RealSpec::OneOf(vec![1.5, 2.0])));
        // Integers, signs, NaN and inf stay numbers (validation rejects what is out of range).
        assert_eq!(parse("(x: 3, id: 1, opt: -1)").unwrap().opt, Some(RealSpec::Value(-1.0)));
        assert!(matches!(parse("(x: NaN, id: 1)").unwrap().x, RealSpec::Value(v) if v.is_nan()));
        assert!(
            matches!(parse("(x: Uniform(NaN, 1.0), id: 1)").unwrap().x, RealSpec::Uniform(a, _) if a.is_nan())
        );
    }

    #[test]
    fn an_unknown_or_misshapen_distribution_is_a_positioned_error_naming_the_forms() {
        let e = parse("(x: Normal(1.0, 2.0), id: 1)").unwrap_err();
        assert!(e.starts_with("1:") && e.contains("Normal") && e.contains("Uniform"), "{e}");
        let e = parse("(x: Uniform(1.0), id: 1)").unwrap_err();
        assert!(e.contains("expected a number, Uniform(lo, hi) or OneOf([...])"), "{e}");
        let e = parse("(x: 1.0, id: Uniform(2, 5))").unwrap_err();
        assert!(e.contains("expected an id or OneOf([ids])") && e.contains("Uniform(2, 5)"), "{e}");
        let e = parse("(x: 1.0, id: 2.5)").unwrap_err();
        assert!(e.contains("expected an id"), "{e}");
    }

    #[test]
    fn a_distribution_where_none_is_allowed_gets_a_hint() {
        let text = "(\n  a: Uniform(1.0, 2.0),\n  b: 1.0)";
        assert!(misplaced_hint(text, 2, 5).is_some());
        assert!(misplaced_hint(text, 2, 1).is_none());
        assert!(misplaced_hint(text, 3, 5).is_none());
        assert!(misplaced_hint(text, 9, 5).is_none());
    }

    #[test]
    fn serializing_writes_the_same_syntax_back() {
        let p = Probe {
            x: RealSpec::Uniform(120.0, 560.0),
            id: IdSpec::OneOf(vec![2, 3]),
            opt: Some(RealSpec::Value(3.5)),
        };
        let text = ron::to_string(&p).unwrap();
        assert_eq!(text, "(x:Uniform(120.0,560.0),id:OneOf([2,3]),opt:Some(3.5))");
        assert_eq!(parse(&text).unwrap(), p);
        let q = Probe { x: RealSpec::OneOf(vec![1.0]), id: IdSpec::Value(7), opt: None };
        assert_eq!(parse(&ron::to_string(&q).unwrap()).unwrap(), q);
    }
}
