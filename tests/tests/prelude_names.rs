//! Generated code uses only fully qualified paths (`::core::option::Option`,
//! `::core::result::Result::Ok`, `::core::clone::Clone`, …), so a model may be named after any
//! item of the standard prelude or a common std or `mbs_runtime` name: each module below
//! defines a type of that name and derives the spring–mass model into it, next to it. With an
//! unqualified `Option<f64>` or `Ok(())` in the emitted code, the crate would not compile.

// The marker types themselves are only named, never constructed.
#[allow(dead_code)]
mod models {
    pub mod option {
        /// The spring–mass model under the name `Option`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Option;
    }
    pub mod some {
        /// The spring–mass model under the name `Some`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Some;
    }
    pub mod none {
        /// The spring–mass model under the name `None`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct None;
    }
    pub mod result {
        /// The spring–mass model under the name `Result`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Result;
    }
    pub mod ok {
        /// The spring–mass model under the name `Ok`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Ok;
    }
    pub mod err {
        /// The spring–mass model under the name `Err`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Err;
    }
    pub mod vec {
        /// The spring–mass model under the name `Vec`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Vec;
    }
    pub mod string {
        /// The spring–mass model under the name `String`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct String;
    }
    pub mod box_ {
        /// The spring–mass model under the name `Box`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Box;
    }
    pub mod tostring {
        /// The spring–mass model under the name `ToString`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct ToString;
    }
    pub mod toowned {
        /// The spring–mass model under the name `ToOwned`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct ToOwned;
    }
    pub mod default {
        /// The spring–mass model under the name `Default`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Default;
    }
    pub mod clone {
        /// The spring–mass model under the name `Clone`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Clone;
    }
    pub mod copy {
        /// The spring–mass model under the name `Copy`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Copy;
    }
    pub mod debug {
        /// The spring–mass model under the name `Debug`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Debug;
    }
    pub mod partialeq {
        /// The spring–mass model under the name `PartialEq`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct PartialEq;
    }
    pub mod eq {
        /// The spring–mass model under the name `Eq`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Eq;
    }
    pub mod partialord {
        /// The spring–mass model under the name `PartialOrd`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct PartialOrd;
    }
    pub mod ord {
        /// The spring–mass model under the name `Ord`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Ord;
    }
    pub mod hash {
        /// The spring–mass model under the name `Hash`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Hash;
    }
    pub mod send {
        /// The spring–mass model under the name `Send`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Send;
    }
    pub mod sync {
        /// The spring–mass model under the name `Sync`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Sync;
    }
    pub mod sized {
        /// The spring–mass model under the name `Sized`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Sized;
    }
    pub mod unpin {
        /// The spring–mass model under the name `Unpin`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Unpin;
    }
    pub mod drop {
        /// The spring–mass model under the name `Drop`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Drop;
    }
    pub mod fn_ {
        /// The spring–mass model under the name `Fn`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Fn;
    }
    pub mod fnmut {
        /// The spring–mass model under the name `FnMut`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct FnMut;
    }
    pub mod fnonce {
        /// The spring–mass model under the name `FnOnce`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct FnOnce;
    }
    pub mod iterator {
        /// The spring–mass model under the name `Iterator`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Iterator;
    }
    pub mod intoiterator {
        /// The spring–mass model under the name `IntoIterator`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct IntoIterator;
    }
    pub mod doubleendediterator {
        /// The spring–mass model under the name `DoubleEndedIterator`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct DoubleEndedIterator;
    }
    pub mod exactsizeiterator {
        /// The spring–mass model under the name `ExactSizeIterator`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct ExactSizeIterator;
    }
    pub mod extend {
        /// The spring–mass model under the name `Extend`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Extend;
    }
    pub mod fromiterator {
        /// The spring–mass model under the name `FromIterator`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct FromIterator;
    }
    pub mod asref {
        /// The spring–mass model under the name `AsRef`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct AsRef;
    }
    pub mod asmut {
        /// The spring–mass model under the name `AsMut`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct AsMut;
    }
    pub mod into {
        /// The spring–mass model under the name `Into`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Into;
    }
    pub mod from {
        /// The spring–mass model under the name `From`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct From;
    }
    pub mod tryfrom {
        /// The spring–mass model under the name `TryFrom`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct TryFrom;
    }
    pub mod tryinto {
        /// The spring–mass model under the name `TryInto`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct TryInto;
    }
    pub mod display {
        /// The spring–mass model under the name `Display`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Display;
    }
    pub mod error {
        /// The spring–mass model under the name `Error`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Error;
    }
    pub mod core_ {
        /// The spring–mass model under the name `Core`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Core;
    }
    pub mod std_ {
        /// The spring–mass model under the name `Std`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Std;
    }
    pub mod alloc_ {
        /// The spring–mass model under the name `Alloc`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Alloc;
    }
    pub mod mbsruntime {
        /// The spring–mass model under the name `MbsRuntime`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct MbsRuntime;
    }
    pub mod model {
        /// The spring–mass model under the name `Model`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Model;
    }
    pub mod modelerror {
        /// The spring–mass model under the name `ModelError`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct ModelError;
    }
    pub mod multibody {
        /// The spring–mass model under the name `Multibody`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Multibody;
    }
    pub mod evaluation {
        /// The spring–mass model under the name `Evaluation`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Evaluation;
    }
    pub mod array {
        /// The spring–mass model under the name `Array`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Array;
    }
    pub mod slice {
        /// The spring–mass model under the name `Slice`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Slice;
    }
    pub mod iter {
        /// The spring–mass model under the name `Iter`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Iter;
    }
    pub mod write {
        /// The spring–mass model under the name `Write`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Write;
    }
    pub mod formatter {
        /// The spring–mass model under the name `Formatter`.
        #[derive(Debug, mbs_runtime::Multibody)]
        #[mbs(spec = "specs/spring_mass.toml")]
        pub struct Formatter;
    }
}

use mbs_runtime::Multibody;

/// Every one of the types works: the derived model evaluates. The potential energy of the
/// spring–mass model at z = −0.1 m against its closed form, `m g z + ½ k (h − z − h)²`
/// = 2·9.81·(−0.1) + ½·800·0.1² = 2.038 J (exact to rounding: 1e-12 relative).
#[test]
fn models_named_after_prelude_items_compile_and_run() {
    let expected = 2.0 * 9.81 * -0.1 + 0.5 * 800.0 * 0.1f64.powi(2);
    let energies = [
        models::result::ResultModel::new().potential_energy(&[-0.1]),
        models::option::OptionModel::new().potential_energy(&[-0.1]),
        models::ok::OkModel::new().potential_energy(&[-0.1]),
        models::some::SomeModel::new().potential_energy(&[-0.1]),
        models::iterator::IteratorModel::new().potential_energy(&[-0.1]),
        models::into::IntoModel::new().potential_energy(&[-0.1]),
    ];
    for v in energies {
        let v = v.unwrap();
        assert!(
            (v - expected).abs() <= 1e-12 * expected.abs(),
            "{v} vs {expected}"
        );
    }
}
