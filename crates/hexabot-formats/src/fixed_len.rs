//! Fixed-length number arrays in files: `[x, y, z]` must hold exactly three numbers.
//!
//! serde's own `[f64; N]` takes the first N elements of a longer TOML array and drops
//! the rest without a word, so `gravity = [0, 0, -9.81, 5]` would load. Every fixed-length
//! field of the leg, robot and scenario files goes through [`array()`] (or [`option`], or
//! [`list`] for a list of points) instead, which refuses any other count with the count
//! in the message; the TOML parser adds the file, line and key.

use serde::de::{Deserializer, Error, SeqAccess, Visitor};
use std::fmt;
use std::marker::PhantomData;

struct ArrayVisitor<const N: usize>;

impl<'de, const N: usize> Visitor<'de> for ArrayVisitor<N> {
    type Value = [f64; N];

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "an array of exactly {N} numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
        let mut out = [0.0; N];
        let mut count = 0usize;
        while let Some(v) = seq.next_element::<f64>()? {
            if count < N {
                out[count] = v;
            }
            count += 1;
        }
        if count != N {
            return Err(A::Error::custom(format!(
                "expected an array of exactly {N} numbers, found {count}"
            )));
        }
        Ok(out)
    }
}

/// `#[serde(deserialize_with = "fixed_len::array")]` for a `[f64; N]` field.
pub fn array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    d.deserialize_seq(ArrayVisitor::<N>)
}

/// `#[serde(default, deserialize_with = "fixed_len::option")]` for an `Option<[f64; N]>`.
pub fn option<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error> {
    array::<D, N>(d).map(Some)
}

struct ListVisitor<const N: usize>(PhantomData<[f64; N]>);

struct Exact<const N: usize>([f64; N]);

impl<'de, const N: usize> serde::Deserialize<'de> for Exact<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        array::<D, N>(d).map(Exact)
    }
}

impl<'de, const N: usize> Visitor<'de> for ListVisitor<N> {
    type Value = Vec<[f64; N]>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "an array of points, each of exactly {N} numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<[f64; N]>, A::Error> {
        let mut out = Vec::new();
        while let Some(Exact(p)) = seq.next_element::<Exact<N>>()? {
            out.push(p);
        }
        Ok(out)
    }
}

/// `#[serde(deserialize_with = "fixed_len::list")]` for a `Vec<[f64; N]>` (a list of points).
pub fn list<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Vec<[f64; N]>, D::Error> {
    d.deserialize_seq(ListVisitor::<N>(PhantomData))
}

#[cfg(test)]
mod tests {
    #[derive(serde::Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    struct T {
        #[serde(deserialize_with = "super::array")]
        a: [f64; 3],
        #[serde(default, deserialize_with = "super::option")]
        b: Option<[f64; 2]>,
        #[serde(default, deserialize_with = "super::list")]
        c: Vec<[f64; 2]>,
    }

    #[test]
    fn exact_counts_load() {
        let t: T = toml::from_str("a = [1, 2, 3]\nb = [4, 5]\nc = [[1, 2], [3, 4]]").unwrap();
        assert_eq!(
            (t.a, t.b, t.c),
            ([1.0, 2.0, 3.0], Some([4.0, 5.0]), vec![[1.0, 2.0], [3.0, 4.0]])
        );
        let t: T = toml::from_str("a = [1, 2, 3]").unwrap();
        assert_eq!((t.b, t.c.len()), (None, 0));
    }

    #[test]
    fn other_counts_are_refused_with_the_count() {
        for (text, found) in [
            ("a = [1, 2, 3, 4]", "found 4"),
            ("a = [1, 2]", "found 2"),
            ("a = [1, 2, 3]\nb = [1, 2, 3]", "found 3"),
            ("a = [1, 2, 3]\nc = [[1, 2], [3, 4, 5]]", "found 3"),
        ] {
            let e = toml::from_str::<T>(text).unwrap_err().to_string();
            assert!(e.contains(found) && e.contains("exactly"), "{text}: {e}");
        }
    }
}
