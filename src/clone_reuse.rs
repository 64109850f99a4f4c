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
