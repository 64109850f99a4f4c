//! `Clone` whose `clone_from` reuses the destination's heap buffers.
//!
//! `#[derive(Clone)]` implements only `clone`; its `clone_from` is the default
//! `*self = source.clone()`, which allocates every `Vec` anew. The FMI layer copies the whole
//! model into its rollback copy before every fmi2DoStep (`clone_from`, instance.rs), so a derived
//! Clone would allocate in every step. This macro writes `clone` and a field-wise `clone_from`
//! (`Vec::clone_from` keeps the capacity; `Option` and arrays forward to their elements). The
//! destructuring makes both exhaustive: a field added to the struct but not to the macro call is
//! a compile error.

macro_rules! clone_reusing_buffers {
    ($ty:ident { $($field:ident),* $(,)? }) => {
        impl Clone for $ty {
            fn clone(&self) -> Self {
                let $ty { $($field),* } = self;
                $ty { $($field: $field.clone()),* }
            }
            fn clone_from(&mut self, source: &Self) {
                let $ty { $($field),* } = self;
                $( $field.clone_from(&source.$field); )*
            }
        }
    };
}
pub(crate) use clone_reusing_buffers;

/// A `Vec` whose `clone` keeps the capacity (a derived one allocates just `len`). For a buffer
/// that grows to a bound reserved up front: the FMI layer's rollback copy is made once by `clone`
/// and refreshed by `clone_from` before every step, so with the full capacity it never
/// reallocates while the source fills up.
#[derive(Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(transparent)]
pub struct CapacityVec<T>(pub Vec<T>);

impl<T: Clone> Clone for CapacityVec<T> {
    fn clone(&self) -> Self {
        let mut v = Vec::with_capacity(self.0.capacity());
        v.extend_from_slice(&self.0);
        CapacityVec(v)
    }
    fn clone_from(&mut self, source: &Self) {
        self.0.clone_from(&source.0);
    }
}

impl<T> std::ops::Deref for CapacityVec<T> {
    type Target = Vec<T>;
    fn deref(&self) -> &Vec<T> {
        &self.0
    }
}

impl<T> std::ops::DerefMut for CapacityVec<T> {
    fn deref_mut(&mut self) -> &mut Vec<T> {
        &mut self.0
    }
}

/// Immutable data shared between a model and its copies (the FMI layer's per-step rollback copy,
/// FMU states): `clone` and `clone_from` share the `Arc` (`clone_from` of the same data does
/// nothing at all), so copying a model does not copy e.g. its engine map. Never mutated after
/// construction, so sharing is invisible: equality, `Debug` and serialization are those of the
/// value (the serialized bytes are exactly those of `T`). `Arc`, not `Rc`: models are `Send`.
#[derive(Debug)]
pub struct Shared<T>(std::sync::Arc<T>);

impl<T> Shared<T> {
    pub fn new(value: T) -> Self {
        Shared(std::sync::Arc::new(value))
    }
}

impl<T> Clone for Shared<T> {
    fn clone(&self) -> Self {
        Shared(std::sync::Arc::clone(&self.0))
    }
    fn clone_from(&mut self, source: &Self) {
        if !std::sync::Arc::ptr_eq(&self.0, &source.0) {
            self.0 = std::sync::Arc::clone(&source.0);
        }
    }
}

impl<T: PartialEq> PartialEq for Shared<T> {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0) || *self.0 == *other.0
    }
}

impl<T> std::ops::Deref for Shared<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

/// Serialized as the `T` (serde's impl for `Arc` needs its `rc` feature).
impl<T: serde::Serialize> serde::Serialize for Shared<T> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        T::serialize(&self.0, serializer)
    }
}

impl<'de, T: serde::Deserialize<'de>> serde::Deserialize<'de> for Shared<T> {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        T::deserialize(deserializer).map(Shared::new)
    }
}

#[cfg(test)]
mod tests {
    use super::Shared;

    #[test]
    fn shared_serializes_as_its_value_and_clones_share() {
        let a = Shared::new(vec![1.0f64, 2.5]);
        assert_eq!(postcard::to_allocvec(&a).unwrap(), postcard::to_allocvec(&vec![1.0f64, 2.5]).unwrap());
        let back: Shared<Vec<f64>> = postcard::from_bytes(&postcard::to_allocvec(&a).unwrap()).unwrap();
        assert_eq!(back, a);
        let mut c = Shared::new(vec![9.0]);
        assert_ne!(c, a);
        c.clone_from(&a);
        assert!(std::sync::Arc::ptr_eq(&c.0, &a.0));
        assert_eq!(*c, vec![1.0, 2.5]);
    }
}
