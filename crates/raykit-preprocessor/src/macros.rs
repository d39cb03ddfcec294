//! The macro table.

use raykit_lexer::TokenKind;
use raykit_span::Span;
use rustc_hash::FxHashMap;

/// A token of a macro body, or a parameter to be replaced.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BodyToken {
    pub kind: TokenKind,
    pub span: Span,
    pub param: u32,
}

impl BodyToken {
    pub const NOT_A_PARAM: u32 = u32::MAX;
}

/// One definition. A definition lives on after `#undef` or a redefinition,
/// since expansions already under way still read it.
pub(crate) struct Macro {
    /// Index into `Preprocessed::macros`.
    pub record: usize,
    pub name_span: Span,
    /// The number of parameters; None for an object-like macro.
    pub arity: Option<usize>,
    /// The body as rayshade tokens, for scene text.
    pub body: Vec<BodyToken>,
    /// The body as C tokens, for `#if` and `#include` lines.
    pub directive_body: Vec<BodyToken>,
    /// Which parameters each body uses: arguments nobody reads are not
    /// expanded.
    pub used_in_body: Vec<bool>,
    pub used_in_directive_body: Vec<bool>,
    pub slot: u32,
    /// The size of the full expansion as last computed, and the table
    /// generation it was computed in.
    pub size_memo: Option<(u32, u64)>,
}

/// What a name currently means, and whether it is being expanded.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Slot {
    pub current: Option<u32>,
    /// How many live expansions of this name enclose the reader; while
    /// non-zero the name is not expanded (cpp's "blue paint").
    pub active: u32,
}

#[derive(Default)]
pub(crate) struct MacroTable {
    pub defs: Vec<Macro>,
    pub slots: Vec<Slot>,
    by_name: FxHashMap<Box<str>, u32>,
    /// First bytes of every name ever defined: most scene names are no
    /// macro, and this turns them away before hashing.
    first_bytes: u128,
    defined: usize,
    /// Bumped by every change, so memoised sizes know they are stale.
    pub generation: u32,
}

impl MacroTable {
    /// Whether no macro is defined now.
    pub fn is_empty(&self) -> bool {
        self.defined == 0
    }

    /// The slot of `name`, if it has ever been a macro.
    #[inline]
    pub fn slot(&self, name: &str) -> Option<u32> {
        if self.defined == 0 {
            return None;
        }
        let first = *name.as_bytes().first()?;
        if first < 128 && self.first_bytes & (1u128 << first) == 0 {
            return None;
        }
        self.by_name.get(name).copied()
    }

    /// The current definition of `name`.
    pub fn current(&self, name: &str) -> Option<u32> {
        self.slots[self.slot(name)? as usize].current
    }

    pub fn is_defined(&self, name: &str) -> bool {
        self.current(name).is_some()
    }

    pub fn slot_or_insert(&mut self, name: &str) -> u32 {
        if let Some(&slot) = self.by_name.get(name) {
            return slot;
        }
        let slot = self.slots.len() as u32;
        self.slots.push(Slot::default());
        self.by_name.insert(name.into(), slot);
        if let Some(&first) = name.as_bytes().first().filter(|&&b| b < 128) {
            self.first_bytes |= 1u128 << first;
        }
        slot
    }

    /// Makes `def` (whose `slot` is set) the meaning of its name.
    pub fn define(&mut self, def: Macro) {
        let slot = def.slot as usize;
        let index = self.defs.len() as u32;
        self.defs.push(def);
        if self.slots[slot].current.replace(index).is_none() {
            self.defined += 1;
        }
        self.generation = self.generation.wrapping_add(1);
    }

    pub fn undefine(&mut self, name: &str) {
        let Some(slot) = self.slot(name) else { return };
        if self.slots[slot as usize].current.take().is_some() {
            self.defined -= 1;
            self.generation = self.generation.wrapping_add(1);
        }
    }
}
