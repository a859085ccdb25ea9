//! The types a render setting's value has ([`Value`]): how each is read from a command-line
//! word and from a scene-file value, and written back as a word.

use super::{
    Antialiasing, GBufferLayout, Gamma, LightingMode, Shading, ShadowCull, ShadowFilter, ToneMapper,
};
use glam::Vec3;

/// A setting's value as the scene file or the command line gives it.
#[derive(Clone, Copy, Debug)]
pub enum Given<'a> {
    /// A command-line word.
    Word(&'a str),
    /// A scene-file value.
    Toml(&'a toml::Value),
}

/// A type a setting's value has: how it is read from a word and from a scene-file value, and
/// written back as a word.
pub trait Value: Sized {
    /// What it looks like, for the docs and `--help`.
    const FORM: &'static str;
    /// Whether `--flag` alone means "on" (and `--no-flag` "off").
    const SWITCH: bool = false;
    /// From a command-line word.
    fn from_word(word: &str) -> Result<Self, String>;
    /// From a scene-file value: a string as its word, numbers and booleans as theirs.
    fn from_toml(v: &toml::Value) -> Result<Self, String> {
        match v {
            toml::Value::String(s) => Self::from_word(s),
            toml::Value::Integer(i) => Self::from_word(&i.to_string()),
            toml::Value::Float(f) => Self::from_word(&f.to_string()),
            toml::Value::Boolean(b) => Self::from_word(&b.to_string()),
            other => Err(format!("got {}, expected {}", kind(other), Self::FORM)),
        }
    }
    /// Back to a word (the docs' defaults, `--help`).
    fn word(&self) -> String;
    /// From either.
    fn from_given(given: Given) -> Result<Self, String> {
        match given {
            Given::Word(w) => Self::from_word(w),
            Given::Toml(v) => Self::from_toml(v),
        }
    }
}

/// What a TOML value is, in words.
pub fn kind(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "text",
        toml::Value::Integer(_) => "a whole number",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "a list",
        toml::Value::Table(_) => "a table",
    }
}

impl Value for u32 {
    const FORM: &'static str = "a whole number";
    fn from_word(word: &str) -> Result<Self, String> {
        word.trim()
            .parse()
            .map_err(|_| format!("{word:?}: expected a whole number ≥ 0"))
    }
    fn word(&self) -> String {
        self.to_string()
    }
}

impl Value for f32 {
    const FORM: &'static str = "a number";
    fn from_word(word: &str) -> Result<Self, String> {
        match word.trim().parse::<f32>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("{word:?}: expected a finite number")),
        }
    }
    fn word(&self) -> String {
        self.to_string()
    }
}

impl Value for bool {
    const FORM: &'static str = "true or false";
    const SWITCH: bool = true;
    fn from_word(word: &str) -> Result<Self, String> {
        match word {
            "true" | "on" => Ok(true),
            "false" | "off" => Ok(false),
            _ => Err(format!("{word:?}: write true or false")),
        }
    }
    fn word(&self) -> String {
        self.to_string()
    }
}

/// Values that are one of a list of words (or, for gamma and the shadow filter, a word with
/// numbers), through their `FromStr` and `Display`.
macro_rules! word_values {
    ($($ty:ty => $form:literal),* $(,)?) => {$(
        impl Value for $ty {
            const FORM: &'static str = $form;
            fn from_word(word: &str) -> Result<Self, String> {
                word.parse()
            }
            fn word(&self) -> String {
                self.to_string()
            }
        }
    )*};
}

word_values! {
    ToneMapper => "paper, reinhard, aces, pbr-neutral, agx or linear",
    Antialiasing => "none, fxaa, ssaa2, ssaa4, ssaa8 or msaa4",
    Shading => "pbr or phong",
    Gamma => "a number > 0 (pow(c, 1/gamma)) or srgb (the exact curve)",
    ShadowCull => "front, back, none or material",
    ShadowFilter => "hardware, or poisson[:TAPS[:RADIUS]] (e.g. poisson:16:2)",
    LightingMode => "auto, per-light or single-pass",
    GBufferLayout => "paper or material-layer",
}

/// A linear colour.
impl Value for Vec3 {
    const FORM: &'static str =
        "a linear colour: [r, g, b] (r,g,b on the command line) or a hex \"rrggbb\"";
    fn from_word(word: &str) -> Result<Self, String> {
        if let Some(c) = super::super::hex_color(word) {
            return Ok(c);
        }
        let parts: Vec<&str> = word.split(',').collect();
        if parts.len() != 3 {
            return Err(format!(
                "{word:?} is not a colour: write r,g,b (linear, e.g. 0.3,0.28,0.6) or six hex digits like e0bd91"
            ));
        }
        let mut c = [0.0; 3];
        for (slot, p) in c.iter_mut().zip(parts) {
            *slot = f32::from_word(p)?;
        }
        color(c)
    }
    fn from_toml(v: &toml::Value) -> Result<Self, String> {
        match v {
            toml::Value::Array(a) => color(numbers::<3>(a, "[r, g, b]")?),
            toml::Value::String(s) => Self::from_word(s),
            other => Err(format!("got {}, expected {}", kind(other), Self::FORM)),
        }
    }
    fn word(&self) -> String {
        format!("{},{},{}", self.x, self.y, self.z)
    }
}

fn color(c: [f32; 3]) -> Result<Vec3, String> {
    if c.iter().any(|v| *v < 0.0 || !v.is_finite()) {
        return Err("colour components must be finite and ≥ 0".into());
    }
    Ok(Vec3::from_array(c))
}

/// `N` numbers from a TOML list.
fn numbers<const N: usize>(a: &[toml::Value], form: &str) -> Result<[f32; N], String> {
    if a.len() != N {
        return Err(format!(
            "got a list of length {}, expected {N} numbers {form}",
            a.len()
        ));
    }
    let mut out = [0.0; N];
    for (slot, v) in out.iter_mut().zip(a) {
        *slot = match v {
            toml::Value::Integer(i) => *i as f32,
            toml::Value::Float(f) => *f as f32,
            other => return Err(format!("got {}, expected {N} numbers {form}", kind(other))),
        };
    }
    Ok(out)
}

/// The shadow bias: glPolygonOffset's constant and slope factors, then the normal offset in
/// shadow-map texels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bias {
    /// glPolygonOffset units.
    pub constant: f32,
    /// glPolygonOffset factor.
    pub slope: f32,
    /// Along the normal, in shadow-map texels.
    pub normal: f32,
}

impl Value for Bias {
    const FORM: &'static str =
        "{ constant, slope, normal } (CONSTANT,SLOPE[,NORMAL] on the command line, e.g. 2,1.5)";
    fn from_word(word: &str) -> Result<Self, String> {
        let bad = || format!("{word:?}: write CONSTANT,SLOPE[,NORMAL], e.g. 2,1.5 or 1,1.5,1");
        let parts: Vec<f32> = word
            .split(',')
            .map(|p| f32::from_word(p).map_err(|_| bad()))
            .collect::<Result<_, _>>()?;
        match parts[..] {
            [constant, slope] => Ok(Bias {
                constant,
                slope,
                normal: 0.0,
            }),
            [constant, slope, normal] => Ok(Bias {
                constant,
                slope,
                normal,
            }),
            _ => Err(bad()),
        }
    }
    fn from_toml(v: &toml::Value) -> Result<Self, String> {
        let toml::Value::Table(t) = v else {
            return Self::from_word(&match v {
                toml::Value::String(s) => s.clone(),
                other => return Err(format!("got {}, expected {}", kind(other), Self::FORM)),
            });
        };
        let mut b = Bias {
            constant: 0.0,
            slope: 0.0,
            normal: 0.0,
        };
        for (k, v) in t {
            let slot = match k.as_str() {
                "constant" => &mut b.constant,
                "slope" => &mut b.slope,
                "normal" => &mut b.normal,
                other => {
                    return Err(format!(
                        "unknown key `{other}` in shadow_bias: use constant, slope and normal"
                    ))
                }
            };
            *slot = f32::from_toml(v).map_err(|m| format!("`{k}` {m}"))?;
        }
        Ok(b)
    }
    fn word(&self) -> String {
        format!("{},{},{}", self.constant, self.slope, self.normal)
    }
}

/// A switch's parts as a command-line word, `KEY=VALUE,…`, made the table a scene file would
/// give (`{ KEY = VALUE, … }`), so both are read by one `from_toml`; `keys` for the message.
pub fn word_table(word: &str, keys: &str) -> Result<toml::Value, String> {
    let mut table = toml::Table::new();
    for part in word.split(',') {
        let (k, v) = part
            .split_once('=')
            .ok_or_else(|| format!("{word:?}: write true, false, or KEY=VALUE,… ({keys})"))?;
        let v = v.trim();
        let value = match v.parse::<i64>() {
            Ok(i) => toml::Value::Integer(i),
            Err(_) => toml::Value::Float(f32::from_word(v)? as f64),
        };
        table.insert(k.trim().to_string(), value);
    }
    Ok(toml::Value::Table(table))
}

/// A switch with parts (`ssao`, `bloom`): `true` / `false` (its default parts), a
/// `{ KEY = VALUE, … }` table (on, with the parts given), or that table as a word
/// `KEY=VALUE,…`. A type says what its parts are; [`switch_from_word`], [`switch_from_toml`]
/// and [`switch_word`] are its [`Value`].
pub trait Switch: super::PassSettings {
    /// Its parts' keys, in the order its word writes them.
    const PARTS: &'static [&'static str];
    /// Whether it is on.
    fn on(&self) -> bool;
    /// Turns it on or off.
    fn turn(&mut self, on: bool);
    /// Sets the part `key` (one of [`Self::PARTS`]) from `v`.
    fn set_part(&mut self, key: &str, v: &toml::Value) -> Result<(), String>;
    /// The part `key`'s value, as a word.
    fn part(&self, key: &str) -> String;
    /// Checks its parts' ranges.
    fn check(&self) -> Result<(), String>;
}

fn switched<T: Switch>(on: bool) -> T {
    let mut s = T::default();
    s.turn(on);
    s
}

/// A [`Switch`] from a command-line word.
pub fn switch_from_word<T: Switch>(word: &str) -> Result<T, String> {
    if let Ok(on) = bool::from_word(word) {
        return Ok(switched(on));
    }
    switch_from_toml(&word_table(word, &T::PARTS.join(", "))?, "")
}

/// A [`Switch`] from a scene-file value; `form` for the message of a value of the wrong kind.
pub fn switch_from_toml<T: Switch>(v: &toml::Value, form: &str) -> Result<T, String> {
    let toml::Value::Table(t) = v else {
        return match v {
            toml::Value::Boolean(on) => Ok(switched(*on)),
            toml::Value::String(s) => switch_from_word(s),
            other => Err(format!("got {}, expected {form}", kind(other))),
        };
    };
    let mut s: T = switched(true);
    for (k, v) in t {
        if !T::PARTS.contains(&k.as_str()) {
            let (last, rest) = T::PARTS.split_last().expect("a switch has parts");
            return Err(format!(
                "unknown key `{k}` in {}: use {}{}{last}",
                T::KEY,
                rest.join(", "),
                if rest.is_empty() { "" } else { " and " }
            ));
        }
        s.set_part(k, v).map_err(|m| format!("`{k}` {m}"))?;
    }
    s.check()?;
    Ok(s)
}

/// A [`Switch`] as a word: `false`, or its parts `KEY=VALUE,…`.
pub fn switch_word<T: Switch>(s: &T) -> String {
    if !s.on() {
        return "false".into();
    }
    let parts: Vec<String> = T::PARTS
        .iter()
        .map(|k| format!("{k}={}", s.part(k)))
        .collect();
    parts.join(",")
}
