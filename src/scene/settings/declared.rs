//! Every `[render]` setting, declared once: its scene-file key, the command-line flag made from
//! it (`shadow_filter` → `--shadow-filter`), the words it takes, its one-line doc and, where it
//! has one, its viewer panel control all come from one entry of [`SETTINGS`]. The scene file
//! (`[render]`), the command line (`pbr-gl render|view`), the viewer's panel and the table in
//! docs/scene-format.md (checked by a test) read this list and nothing else.
//!
//! A value is written the same way everywhere: the word a flag takes is the string a scene
//! file may give (`shadow_filter = "poisson:16:2"`, `--shadow-filter poisson:16:2`); a scene
//! file may also give a number, a boolean, `[r, g, b]` or a `{ … }` table where the value has
//! parts.

use super::{
    Antialiasing, GBufferLayout, Gamma, LightingMode, RenderSettings, Shading, ShadowCull,
    ShadowFilter, SsaoSettings, ToneMapper,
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
fn kind(v: &toml::Value) -> &'static str {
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
    Antialiasing => "none, fxaa, ssaa2, ssaa4 or ssaa8",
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

impl Value for SsaoSettings {
    const FORM: &'static str = "true, false, or { radius, samples, intensity, bias } (radius=0.5,samples=16 on the command line)";
    const SWITCH: bool = true;
    fn from_word(word: &str) -> Result<Self, String> {
        if let Ok(on) = bool::from_word(word) {
            return Ok(SsaoSettings {
                enabled: on,
                ..SsaoSettings::default()
            });
        }
        let mut table = toml::Table::new();
        for part in word.split(',') {
            let (k, v) = part.split_once('=').ok_or_else(|| {
                format!("{word:?}: write true, false, or KEY=VALUE,… (radius, samples, intensity, bias)")
            })?;
            let v = v.trim();
            let value = match v.parse::<i64>() {
                Ok(i) => toml::Value::Integer(i),
                Err(_) => toml::Value::Float(f32::from_word(v)? as f64),
            };
            table.insert(k.trim().to_string(), value);
        }
        Self::from_toml(&toml::Value::Table(table))
    }
    fn from_toml(v: &toml::Value) -> Result<Self, String> {
        let toml::Value::Table(t) = v else {
            return match v {
                toml::Value::Boolean(on) => Ok(SsaoSettings {
                    enabled: *on,
                    ..SsaoSettings::default()
                }),
                toml::Value::String(s) => Self::from_word(s),
                other => Err(format!("got {}, expected {}", kind(other), Self::FORM)),
            };
        };
        let mut s = SsaoSettings {
            enabled: true,
            ..SsaoSettings::default()
        };
        for (k, v) in t {
            let bad = |m: String| format!("`{k}` {m}");
            match k.as_str() {
                "radius" => s.radius = f32::from_toml(v).map_err(bad)?,
                "samples" => s.samples = u32::from_toml(v).map_err(bad)?,
                "intensity" => s.intensity = f32::from_toml(v).map_err(bad)?,
                "bias" => s.bias = f32::from_toml(v).map_err(bad)?,
                other => {
                    return Err(format!(
                        "unknown key `{other}` in ssao: use radius, samples, intensity and bias"
                    ))
                }
            }
        }
        s.validate()?;
        Ok(s)
    }
    fn word(&self) -> String {
        if self.enabled {
            format!(
                "radius={},samples={},intensity={},bias={}",
                self.radius, self.samples, self.intensity, self.bias
            )
        } else {
            "false".into()
        }
    }
}

/// A control of the viewer's panel for a setting.
#[derive(Clone, Copy)]
pub enum Control {
    /// A slider over `min..=max` (logarithmic where `log`).
    Slider {
        /// The value it shows.
        get: fn(&RenderSettings) -> f32,
        /// Sets it.
        set: fn(&mut RenderSettings, f32),
        /// Its range.
        min: f32,
        /// Its range.
        max: f32,
        /// A logarithmic scale.
        log: bool,
    },
    /// A check box.
    Toggle {
        /// Whether it is on.
        get: fn(&RenderSettings) -> bool,
        /// Turns it on or off.
        set: fn(&mut RenderSettings, bool),
    },
}

/// One setting: everything the scene file, the command line, the panel and the docs know of it.
#[derive(Clone, Copy)]
pub struct Setting {
    /// The `[render]` key; the flag is `--` and this with `-` for `_`.
    pub key: &'static str,
    /// The pass whose setting it is (its `PassInfo` name), or `frame` for the image's own.
    pub pass: &'static str,
    /// One line on what it does.
    pub doc: &'static str,
    /// What its value looks like.
    pub form: &'static str,
    /// `--flag` alone turns it on, `--no-flag` off.
    pub switch: bool,
    /// A setting it cannot be given with (`exposure` and `exposure_ev`).
    pub conflicts: Option<&'static str>,
    /// Its control in the viewer's panel, if it has one.
    pub control: Option<Control>,
    set: fn(&mut RenderSettings, Given) -> Result<(), String>,
    get: fn(&RenderSettings) -> String,
}

impl Setting {
    /// The command-line flag, without its dashes.
    pub fn flag(&self) -> String {
        self.key.replace('_', "-")
    }

    /// Sets it in `s` from `given`; the message says what is wrong (not where).
    pub fn set(&self, s: &mut RenderSettings, given: Given) -> Result<(), String> {
        (self.set)(s, given)
    }

    /// Its value in `s`, as a word.
    pub fn get(&self, s: &RenderSettings) -> String {
        (self.get)(s)
    }

    const fn with_control(mut self, control: Control) -> Self {
        self.control = Some(control);
        self
    }

    const fn form(mut self, form: &'static str) -> Self {
        self.form = form;
        self
    }

    const fn conflicting(mut self, other: &'static str) -> Self {
        self.conflicts = Some(other);
        self
    }
}

/// The setting `key`, if there is one.
pub fn setting(key: &str) -> Option<&'static Setting> {
    SETTINGS.iter().find(|s| s.key == key)
}

/// A setting that is a place of [`RenderSettings`] of a [`Value`] type.
macro_rules! setting {
    ($key:literal, $pass:literal, $doc:literal, $ty:ty, |$s:ident| $place:expr) => {
        Setting {
            key: $key,
            pass: $pass,
            doc: $doc,
            form: <$ty as Value>::FORM,
            switch: <$ty as Value>::SWITCH,
            conflicts: None,
            control: None,
            set: |$s, given| {
                $place = <$ty as Value>::from_given(given)?;
                Ok(())
            },
            get: |$s| Value::word(&$place),
        }
    };
}

/// A size's form: 1..=[`super::MAX_SIZE`].
const SIZE: &str = "a whole number of pixels, 1..=16384";

/// Every setting, in the order they are applied (a later one may refine an earlier one: the
/// filter's taps after the filter).
pub const SETTINGS: &[Setting] = &[
    setting!("width", "frame", "image width in pixels", u32, |s| s.width).form(SIZE),
    setting!("height", "frame", "image height in pixels", u32, |s| s
        .height)
    .form(SIZE),
    setting!(
        "exposure",
        "tonemap",
        "the luminance's multiplier before tone mapping, 1 − exp(−L · exposure) in the paper's",
        f32,
        |s| s.exposure
    )
    .conflicting("exposure_ev")
    .with_control(Control::Slider {
        get: |s| s.exposure,
        set: |s, v| s.exposure = v,
        min: 0.001,
        max: 10.0,
        log: true,
    }),
    Setting {
        key: "exposure_ev",
        pass: "tonemap",
        doc: "the exposure in stops: the luminance times 2^EV",
        form: "a number of stops, |EV| < 126",
        switch: false,
        conflicts: Some("exposure"),
        control: None,
        set: |s, given| {
            let ev = f32::from_given(given)?;
            let e = 2f32.powf(ev);
            if !(e > 0.0 && e.is_finite()) {
                return Err(format!(
                    "{ev}: 2^ev must be a finite number > 0 (|ev| < 126)"
                ));
            }
            s.exposure = e;
            Ok(())
        },
        get: |s| s.exposure.log2().to_string(),
    },
    setting!("tonemap", "tonemap", "the tone mapper", ToneMapper, |s| s
        .tonemap),
    setting!(
        "white_point",
        "tonemap",
        "Reinhard's white point: the exposed value that maps to 1",
        f32,
        |s| s.white_point
    ),
    setting!("gamma", "tonemap", "the output encoding", Gamma, |s| s
        .gamma),
    setting!(
        "aa",
        "frame",
        "antialiasing: FXAA on the 8-bit image, or every pass supersampled k × k",
        Antialiasing,
        |s| s.aa
    )
    .with_control(Control::Toggle {
        get: |s| s.aa == Antialiasing::Fxaa,
        set: |s, on| {
            s.aa = if on {
                Antialiasing::Fxaa
            } else {
                Antialiasing::None
            }
        },
    }),
    setting!(
        "shading",
        "lighting",
        "the shading model: the paper's Cook-Torrance, or Blinn-Phong with converted parameters",
        Shading,
        |s| s.shading
    ),
    setting!(
        "ambient",
        "ambient",
        "the flat ambient light, ambient · albedo on every object, and the background",
        Vec3,
        |s| s.ambient
    ),
    setting!(
        "lighting",
        "lighting",
        "the paper's pass per light, one loop over up to 16 lights, or auto (the loop from two)",
        LightingMode,
        |s| s.lighting
    ),
    setting!(
        "gbuffer",
        "gbuffer",
        "the paper's two layers, or a third with the sampled materials",
        GBufferLayout,
        |s| s.gbuffer
    ),
    setting!(
        "shadow_map_size",
        "shadow",
        "the shadow maps' side in texels (a light may set its own)",
        u32,
        |s| s.shadow.map_size
    )
    .form(SIZE),
    setting!(
        "shadow_cull",
        "shadow",
        "the faces the shadow pass culls (material: a single-sided object's back faces)",
        ShadowCull,
        |s| s.shadow.cull
    ),
    Setting {
        key: "shadow_bias",
        pass: "shadow",
        doc: "the shadow bias: glPolygonOffset's units and factor, the normal offset in texels",
        form: <Bias as Value>::FORM,
        switch: false,
        conflicts: None,
        control: None,
        set: |s, given| {
            let b = Bias::from_given(given)?;
            s.shadow.bias_constant = b.constant;
            s.shadow.bias_slope = b.slope;
            s.shadow.bias_normal = b.normal;
            Ok(())
        },
        get: |s| {
            Bias {
                constant: s.shadow.bias_constant,
                slope: s.shadow.bias_slope,
                normal: s.shadow.bias_normal,
            }
            .word()
        },
    },
    setting!(
        "shadow_filter",
        "lighting",
        "the shadow lookup: the paper's 2 × 2 comparison, or a rotated Poisson disc",
        ShadowFilter,
        |s| s.shadow.filter
    ),
    Setting {
        key: "shadow_taps",
        pass: "lighting",
        doc: "the Poisson filter's taps, 1..=32 (after shadow_filter)",
        form: "a whole number, 1..=32",
        switch: false,
        conflicts: None,
        control: None,
        set: |s, given| {
            let n = u32::from_given(given)?;
            match &mut s.shadow.filter {
                ShadowFilter::Poisson { taps, .. } => *taps = n,
                ShadowFilter::Hardware => {
                    s.shadow.filter = ShadowFilter::Poisson {
                        taps: n,
                        radius: ShadowFilter::DEFAULT_RADIUS,
                    }
                }
            }
            s.shadow.filter.validate()
        },
        get: |s| match s.shadow.filter {
            ShadowFilter::Poisson { taps, .. } => taps.to_string(),
            ShadowFilter::Hardware => "-".into(),
        },
    },
    Setting {
        key: "shadow_radius",
        pass: "lighting",
        doc: "the Poisson filter's radius in shadow-map texels (after shadow_filter)",
        form: "a number > 0",
        switch: false,
        conflicts: None,
        control: None,
        set: |s, given| {
            let r = f32::from_given(given)?;
            match &mut s.shadow.filter {
                ShadowFilter::Poisson { radius, .. } => *radius = r,
                ShadowFilter::Hardware => {
                    s.shadow.filter = ShadowFilter::Poisson {
                        taps: ShadowFilter::DEFAULT_TAPS,
                        radius: r,
                    }
                }
            }
            s.shadow.filter.validate()
        },
        get: |s| match s.shadow.filter {
            ShadowFilter::Poisson { radius, .. } => radius.to_string(),
            ShadowFilter::Hardware => "-".into(),
        },
    },
    setting!(
        "ssao",
        "ssao",
        "screen-space ambient occlusion, with its radius, samples, intensity and bias",
        SsaoSettings,
        |s| s.ssao
    )
    .with_control(Control::Toggle {
        get: |s| s.ssao.enabled,
        set: |s, on| s.ssao.enabled = on,
    }),
];

/// Sets `key` from `given` in `s`. An unknown key's message lists the keys.
pub fn set(s: &mut RenderSettings, key: &str, given: Given) -> Result<(), String> {
    match setting(key) {
        Some(setting) => setting.set(s, given),
        None => Err(unknown(key)),
    }
}

/// Sets `setting` from `given` in `s`, then checks `s` ([`RenderSettings::validate`]): `s`
/// held valid settings, so an error is this value's (alone or with the others: a size
/// supersampled past the limit).
pub fn apply(s: &mut RenderSettings, setting: &Setting, given: Given) -> Result<(), String> {
    setting.set(s, given)?;
    s.validate().map_err(|e| match e {
        crate::Error::Invalid { message, .. } => message,
        other => other.to_string(),
    })
}

/// The message for an unknown key: the closest known one, and all of them.
pub fn unknown(key: &str) -> String {
    let closest = SETTINGS
        .iter()
        .map(|s| (strsim::levenshtein(key, s.key), s.key))
        .min()
        .filter(|(d, _)| *d <= 3)
        .map(|(_, k)| format!(" (did you mean `{k}`?)"))
        .unwrap_or_default();
    let keys: Vec<&str> = SETTINGS.iter().map(|s| s.key).collect();
    format!(
        "unknown key `{key}` in [render]{closest}: the keys are look, {}",
        keys.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_word_and_a_toml_value_set_the_same() {
        for (key, word, toml) in [
            (
                "shadow_filter",
                "poisson:8:2",
                toml::Value::String("poisson:8:2".into()),
            ),
            ("exposure", "0.5", toml::Value::Float(0.5)),
            ("width", "640", toml::Value::Integer(640)),
            ("ssao", "true", toml::Value::Boolean(true)),
            (
                "ambient",
                "0.1,0.2,0.3",
                toml::Value::Array(vec![0.1.into(), 0.2.into(), 0.3.into()]),
            ),
        ] {
            let (mut a, mut b) = (RenderSettings::default(), RenderSettings::default());
            set(&mut a, key, Given::Word(word)).unwrap();
            set(&mut b, key, Given::Toml(&toml)).unwrap();
            assert_eq!(a, b, "{key}");
            assert_ne!(a, RenderSettings::default(), "{key}");
            let back = setting(key).unwrap().get(&a);
            let mut c = RenderSettings::default();
            set(&mut c, key, Given::Word(&back)).unwrap();
            assert_eq!(a, c, "{key}: {back}");
        }
        assert!(unknown("shadow_filtr").contains("did you mean `shadow_filter`"));
        assert!(SIZE.ends_with(&super::super::MAX_SIZE.to_string()));
    }

    #[test]
    fn keys_are_unique_and_conflicts_name_settings() {
        for (i, s) in SETTINGS.iter().enumerate() {
            assert!(
                SETTINGS[i + 1..].iter().all(|o| o.key != s.key),
                "{}",
                s.key
            );
            if let Some(c) = s.conflicts {
                assert_eq!(setting(c).unwrap().conflicts, Some(s.key));
            }
        }
    }
}
