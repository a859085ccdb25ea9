//! Settings a pass owns: declared in the pass's own file, kept in [`RenderSettings`] by type.
//!
//! `scene` reads the scene file and so holds the settings, and the renderer depends on
//! `scene`; a pass's settings type therefore cannot be a field `scene` names without `scene`
//! importing the renderer. Instead a pass declares its type (a [`PassSettings`]) and its
//! [`Setting`](super::declared::Setting) entry in its own file, and registers the entry in
//! [`PASS_SETTINGS`](super::declared::PASS_SETTINGS) with `#[distributed_slice]` (the
//! `linkme` crate: the linker gathers the entries, so no list here names them). Its values
//! live in [`RenderSettings`] by type: `settings.pass::<BloomSettings>()`, absent meaning its
//! default.

use super::values::Value;
use super::RenderSettings;
use std::any::{Any, TypeId};
use std::fmt::Debug;

/// The settings of one pass, declared in that pass's file.
pub trait PassSettings:
    Value + Clone + Debug + Default + PartialEq + Send + Sync + 'static
{
    /// What an error calls it: its `[render]` key.
    const KEY: &'static str;
    /// Checks its ranges; the message says what is wrong (not where).
    fn validate(&self) -> Result<(), String> {
        Ok(())
    }
}

/// A [`PassSettings`] of some type.
trait Erased: Any + Debug + Send + Sync {
    fn clone_box(&self) -> Box<dyn Erased>;
    fn same(&self, other: Option<&dyn Erased>) -> bool;
    fn check(&self) -> Result<(), (&'static str, String)>;
    fn any(&self) -> &dyn Any;
    fn any_mut(&mut self) -> &mut dyn Any;
}

impl<T: PassSettings> Erased for T {
    fn clone_box(&self) -> Box<dyn Erased> {
        Box::new(self.clone())
    }
    /// Equal to `other`, or (where there is none) to the default.
    fn same(&self, other: Option<&dyn Erased>) -> bool {
        match other {
            Some(o) => o.any().downcast_ref::<T>() == Some(self),
            None => *self == T::default(),
        }
    }
    fn check(&self) -> Result<(), (&'static str, String)> {
        self.validate().map_err(|m| (T::KEY, m))
    }
    fn any(&self) -> &dyn Any {
        self
    }
    fn any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// The passes' own settings, by type; a type not held has its default.
#[derive(Debug, Default)]
pub struct OwnedSettings(Vec<Box<dyn Erased>>);

impl OwnedSettings {
    fn find(&self, id: TypeId) -> Option<&dyn Erased> {
        self.0
            .iter()
            .map(|b| &**b)
            .find(|e| e.any().type_id() == id)
    }

    /// Every held value's check, the first failure with its key.
    pub(super) fn validate(&self) -> Result<(), (&'static str, String)> {
        self.0.iter().try_for_each(|e| e.check())
    }
}

impl Clone for OwnedSettings {
    fn clone(&self) -> Self {
        OwnedSettings(self.0.iter().map(|e| e.clone_box()).collect())
    }
}

impl PartialEq for OwnedSettings {
    /// The same values, a missing one counting as its default.
    fn eq(&self, other: &Self) -> bool {
        let covers = |a: &Self, b: &Self| a.0.iter().all(|e| e.same(b.find(e.any().type_id())));
        covers(self, other) && covers(other, self)
    }
}

impl RenderSettings {
    /// The settings of the pass that declared `T` (its default where none were given).
    pub fn pass<T: PassSettings>(&self) -> T {
        self.owned
            .find(TypeId::of::<T>())
            .and_then(|e| e.any().downcast_ref::<T>())
            .cloned()
            .unwrap_or_default()
    }

    /// The settings of the pass that declared `T`, to change.
    pub fn pass_mut<T: PassSettings>(&mut self) -> &mut T {
        let list = &mut self.owned.0;
        let at = match list
            .iter()
            .position(|e| e.any().type_id() == TypeId::of::<T>())
        {
            Some(i) => i,
            None => {
                list.push(Box::new(T::default()));
                list.len() - 1
            }
        };
        list[at]
            .any_mut()
            .downcast_mut::<T>()
            .expect("held under its own type")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Debug, Default, PartialEq)]
    struct Knob(u32);

    impl Value for Knob {
        const FORM: &'static str = "a whole number";
        fn from_word(word: &str) -> Result<Self, String> {
            u32::from_word(word).map(Knob)
        }
        fn word(&self) -> String {
            self.0.to_string()
        }
    }

    impl PassSettings for Knob {
        const KEY: &'static str = "knob";
        fn validate(&self) -> Result<(), String> {
            if self.0 > 9 {
                return Err(format!("{}: give 0..=9", self.0));
            }
            Ok(())
        }
    }

    #[test]
    fn a_missing_value_is_its_default_and_equal_to_it() {
        let mut a = RenderSettings::default();
        assert_eq!(a.pass::<Knob>(), Knob(0));
        let b = a.clone();
        a.pass_mut::<Knob>().0 = 0; // held now, still the default
        assert_eq!(a, b);
        a.pass_mut::<Knob>().0 = 3;
        assert_ne!(a, b);
        assert_eq!(a.clone().pass::<Knob>(), Knob(3));
        a.pass_mut::<Knob>().0 = 12;
        let e = a.validate().unwrap_err().to_string();
        assert!(e.contains("knob") && e.contains("give 0..=9"), "{e}");
    }
}
