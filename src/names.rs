//! Choices named by words: the planners, the outer methods, the surrogates, a CSV's depth
//! direction, the synthetic sites. Each is one enum in the module it belongs to, with its
//! words here ([`Named`]), so that the library, the scenario file (serde), the command line
//! (clap, `crate::cli`) and the Python package (serde) read and write the same words, with
//! no copy of the enum anywhere.

/// An enum whose values are named by words (docs/cli.md gives each flag's).
pub trait Named: Copy + PartialEq + 'static {
    /// What the values are, in the plural, for messages: `planners`.
    const WHAT: &'static str;

    /// Every value, in the order the help lists them.
    const ALL: &'static [Self];

    /// The value's word, as the command line, the scenario and the JSON write it.
    fn name(self) -> &'static str;

    /// One line on what it is, for `--help`.
    fn help(self) -> &'static str;

    /// The value named `word`, or a message listing the words.
    fn from_name(word: &str) -> Result<Self, String> {
        Self::ALL.iter().copied().find(|v| v.name() == word).ok_or_else(|| {
            let words: Vec<&str> = Self::ALL.iter().map(|v| v.name()).collect();
            format!(
                "`{}` is none of the {}: {}",
                crate::input::echo(word),
                Self::WHAT,
                words.join(", ")
            )
        })
    }
}

/// `Display`, `FromStr` and serde (as the word) for [`Named`] enums.
#[macro_export]
#[doc(hidden)]
macro_rules! named_words {
    ($($t:ty),* $(,)?) => {$(
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str($crate::names::Named::name(*self))
            }
        }

        impl std::str::FromStr for $t {
            type Err = String;
            fn from_str(word: &str) -> Result<Self, String> {
                <$t as $crate::names::Named>::from_name(word)
            }
        }

        impl serde::Serialize for $t {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                serializer.serialize_str($crate::names::Named::name(*self))
            }
        }

        impl<'de> serde::Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                let word = <std::borrow::Cow<'de, str>>::deserialize(deserializer)?;
                <$t as $crate::names::Named>::from_name(&word).map_err(serde::de::Error::custom)
            }
        }
    )*};
}
