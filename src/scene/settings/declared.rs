//! Every `[render]` setting, declared once: its scene-file key, the command-line flag made from
//! it (`shadow_filter` → `--shadow-filter`), the words it takes, its one-line doc and, where it
//! has one, its viewer panel control all come from one [`Setting`] — an entry of [`SETTINGS`]
//! (the frame's own) or of [`PASS_SETTINGS`] (declared in the file of the pass that owns it,
//! `render/bloom.rs`). The scene file (`[render]`), the command line (`pbr-gl render|view`),
//! the viewer's panel, Python's `set_render` and the table in docs/scene-format.md (checked by
//! a test) read both, through [`all`], and nothing else.
//!
//! A value is written the same way everywhere: the word a flag takes is the string a scene
//! file may give (`shadow_filter = "poisson:16:2"`, `--shadow-filter poisson:16:2`); a scene
//! file may also give a number, a boolean, `[r, g, b]` or a `{ … }` table where the value has
//! parts.

pub use super::owned::PassSettings;
pub use super::values::{
    kind, switch_from_toml, switch_from_word, switch_word, word_table, Bias, Given, Switch, Value,
};
use super::{
    Antialiasing, GBufferLayout, Gamma, LightingMode, RenderSettings, Shading, ShadowCull,
    ShadowFilter, ToneMapper,
};
use glam::Vec3;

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

    /// The setting of a pass's own settings type `T` (declared in the pass's file, registered
    /// in [`PASS_SETTINGS`]): key `T::KEY`, its value's form and switch.
    pub const fn owned<T: PassSettings>(pass: &'static str, doc: &'static str) -> Self {
        Setting {
            key: T::KEY,
            pass,
            doc,
            form: T::FORM,
            switch: T::SWITCH,
            conflicts: None,
            control: None,
            set: set_owned::<T>,
            get: get_owned::<T>,
        }
    }

    /// [`Setting::owned`] of a pass's switch with parts ([`Switch`]: `ssao`, `bloom`), its
    /// panel control a check box that turns it on and off.
    pub const fn switch<T: Switch>(pass: &'static str, doc: &'static str) -> Self {
        Self::owned::<T>(pass, doc).with_control(Control::Toggle {
            get: switch_on::<T>,
            set: switch_turn::<T>,
        })
    }

    /// With a control in the viewer's panel.
    pub const fn with_control(mut self, control: Control) -> Self {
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

fn set_owned<T: PassSettings>(s: &mut RenderSettings, given: Given) -> Result<(), String> {
    *s.pass_mut::<T>() = T::from_given(given)?;
    Ok(())
}

fn get_owned<T: PassSettings>(s: &RenderSettings) -> String {
    s.pass::<T>().word()
}

fn switch_on<T: Switch>(s: &RenderSettings) -> bool {
    s.pass::<T>().on()
}

fn switch_turn<T: Switch>(s: &mut RenderSettings, on: bool) {
    s.pass_mut::<T>().turn(on)
}

/// The settings passes declare in their own files, one `#[distributed_slice(PASS_SETTINGS)]`
/// static each (gathered by the linker, in no particular order: [`all`] sorts them).
#[linkme::distributed_slice]
pub static PASS_SETTINGS: [Setting];

/// Every setting: [`SETTINGS`] in their order, then the passes' own by key.
pub fn all() -> &'static [&'static Setting] {
    static ALL: std::sync::OnceLock<Vec<&'static Setting>> = std::sync::OnceLock::new();
    ALL.get_or_init(|| {
        let mut owned: Vec<&'static Setting> = PASS_SETTINGS.iter().collect();
        owned.sort_by_key(|s| s.key);
        SETTINGS.iter().chain(owned).collect()
    })
}

/// The setting `key`, if there is one.
pub fn setting(key: &str) -> Option<&'static Setting> {
    all().iter().copied().find(|s| s.key == key)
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
        "antialiasing: FXAA on the 8-bit image, every pass supersampled k × k, or 4 samples a pixel shaded once (msaa4, in frames drawn forward)",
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
        "the paper's pass per light, one loop over up to 32 lights, or auto (the loop from two)",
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
    // (For checking one value alone, on settings that were valid: a file's or a command
    // line's several values are set, then checked together.)
    setting.set(s, given)?;
    s.validate().map_err(|e| match e {
        crate::Error::Invalid { message, .. } => message,
        other => other.to_string(),
    })
}

/// The key a [`RenderSettings::validate`] error is about, from its `what`.
pub fn key_of(what: &str) -> &'static str {
    match what {
        "antialiasing" => "aa",
        other => all()
            .iter()
            .find(|s| s.key == other.replace(' ', "_"))
            .map_or("render", |s| s.key),
    }
}

/// The message for an unknown key: the closest known one, and all of them.
pub fn unknown(key: &str) -> String {
    let closest = all()
        .iter()
        .map(|s| (strsim::levenshtein(key, s.key), s.key))
        .min()
        .filter(|(d, _)| *d <= 3)
        .map(|(_, k)| format!(" (did you mean `{k}`?)"))
        .unwrap_or_default();
    let keys: Vec<&str> = all().iter().map(|s| s.key).collect();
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
        let all = all();
        for (i, s) in all.iter().enumerate() {
            assert!(all[i + 1..].iter().all(|o| o.key != s.key), "{}", s.key);
            if let Some(c) = s.conflicts {
                assert_eq!(setting(c).unwrap().conflicts, Some(s.key));
            }
        }
    }
}
