//! Names and what they refer to.
//!
//! rayshade reads a file once, top to bottom: a surface, a named object or
//! a variable must be defined before it is used, and each use refers to the
//! definition in force at that point. Surfaces and named objects are global
//! (one defined inside an aggregate is seen after its `end`); only
//! `applysurf` is scoped to its aggregate. The three kinds have separate
//! namespaces: csg.ray has a surface and an object both called `s1`.
//!
//! Every definition and every use is recorded with its span in a
//! [`NameIndex`], for the language server (go to definition, references,
//! rename) and the linter (unused names).

use raykit_diagnostics::Diagnostic;
use raykit_parser::ast::{self, SmolStr};
use raykit_span::{FileId, Span};
use rustc_hash::FxHashMap;

use crate::eval::{VarId, PREDEFINED_VARIABLES};
use crate::objects::ObjectId;
use crate::surfaces::SurfaceId;

#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum NameKind {
    Surface,
    Object,
    Variable,
}

impl NameKind {
    pub fn noun(self) -> &'static str {
        match self {
            NameKind::Surface => "surface",
            NameKind::Object => "object",
            NameKind::Variable => "variable",
        }
    }
}

/// What a definition defines.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Target {
    Surface(SurfaceId),
    Object(ObjectId),
    Variable(VarId),
}

impl Target {
    pub fn kind(self) -> NameKind {
        match self {
            Target::Surface(_) => NameKind::Surface,
            Target::Object(_) => NameKind::Object,
            Target::Variable(_) => NameKind::Variable,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct DefinitionId(pub u32);

#[derive(Clone, PartialEq, Debug)]
pub struct Definition {
    pub name: SmolStr,
    /// The name where it is defined.
    pub span: Span,
    /// The whole defining item (`surface red diffuse 1 0 0`).
    pub item: Span,
    pub target: Target,
    /// How many uses refer to it, recorded in `references` or not.
    pub uses: u32,
}

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Reference {
    pub kind: NameKind,
    pub span: Span,
    /// `None` when the name was not defined at this point.
    pub definition: Option<DefinitionId>,
}

/// Every definition and use of a name, in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NameIndex {
    pub definitions: Vec<Definition>,
    /// Every use, unless the scene was built without
    /// [`crate::BuildOptions::record_every_use`]: then only the uses of
    /// variables and the uses that found no definition.
    pub references: Vec<Reference>,
}

/// A name under the cursor.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum NameAt<'a> {
    Definition(DefinitionId, &'a Definition),
    Reference(&'a Reference),
}

impl NameIndex {
    pub fn definition(&self, id: DefinitionId) -> &Definition {
        &self.definitions[id.0 as usize]
    }

    pub fn references_to(&self, id: DefinitionId) -> impl Iterator<Item = &Reference> + '_ {
        self.references
            .iter()
            .filter(move |reference| reference.definition == Some(id))
    }

    /// Definitions that nothing refers to, in file order.
    pub fn unused(&self) -> impl Iterator<Item = (DefinitionId, &Definition)> + '_ {
        self.definitions
            .iter()
            .enumerate()
            .filter(|(_, definition)| definition.uses == 0)
            .map(|(i, definition)| (DefinitionId(i as u32), definition))
    }

    /// The definition or use whose name covers `offset` in `file`.
    pub fn at(&self, file: FileId, offset: u32) -> Option<NameAt<'_>> {
        let covers = |span: &Span| span.file == file && span.start <= offset && offset <= span.end;
        if let Some((i, definition)) = self
            .definitions
            .iter()
            .enumerate()
            .find(|(_, d)| covers(&d.span))
        {
            return Some(NameAt::Definition(DefinitionId(i as u32), definition));
        }
        self.references
            .iter()
            .find(|r| covers(&r.span))
            .map(NameAt::Reference)
    }
}

/// A use that found no definition; judged at the end, when it is known
/// whether a definition comes later.
struct Unresolved {
    kind: NameKind,
    name: SmolStr,
    span: Span,
    /// How many definitions existed when the name was used: the ones a
    /// fix may suggest.
    definitions_before: usize,
}

/// The names in force while the file is read.
pub(crate) struct Scope {
    pub index: NameIndex,
    current: [FxHashMap<SmolStr, DefinitionId>; 3],
    /// The definitions the last few lookups found: the objects of a large
    /// scene share a few surfaces, and comparing a name with these costs
    /// a fraction of hashing it.
    recently_found: [Option<(NameKind, SmolStr, DefinitionId)>; RECENTLY_FOUND],
    /// Where in `recently_found` the next one found goes.
    next_recent: usize,
    unresolved: Vec<Unresolved>,
    record_every_use: bool,
}

const RECENTLY_FOUND: usize = 4;

impl Scope {
    pub fn new(record_every_use: bool) -> Self {
        Scope {
            index: NameIndex::default(),
            current: Default::default(),
            recently_found: Default::default(),
            next_recent: 0,
            unresolved: Vec::new(),
            record_every_use,
        }
    }

    fn table(&self, kind: NameKind) -> &FxHashMap<SmolStr, DefinitionId> {
        &self.current[kind as usize]
    }

    /// Records a definition; returns the one it replaces, if any.
    pub fn define(&mut self, name: &ast::Name, item: Span, target: Target) -> Option<DefinitionId> {
        let id = DefinitionId(self.index.definitions.len() as u32);
        self.index.definitions.push(Definition {
            name: name.text.clone(),
            span: name.span,
            item,
            target,
            uses: 0,
        });
        self.recently_found = Default::default();
        self.current[target.kind() as usize].insert(name.text.clone(), id)
    }

    fn find(&mut self, kind: NameKind, text: &SmolStr) -> Option<DefinitionId> {
        let mut recent = self.recently_found.iter().flatten();
        if let Some((_, _, id)) = recent.find(|(k, t, _)| *k == kind && t == text) {
            return Some(*id);
        }
        let found = self.table(kind).get(text.as_str()).copied()?;
        self.recently_found[self.next_recent] = Some((kind, text.clone(), found));
        self.next_recent = (self.next_recent + 1) % RECENTLY_FOUND;
        Some(found)
    }

    /// Records a use and returns what it refers to.
    pub fn lookup(&mut self, kind: NameKind, name: &ast::Name) -> Option<Target> {
        let definition = self.find(kind, &name.text);
        if self.record_every_use || definition.is_none() || kind == NameKind::Variable {
            self.index.references.push(Reference {
                kind,
                span: name.span,
                definition,
            });
        }
        match definition {
            Some(id) => {
                let definition = &mut self.index.definitions[id.0 as usize];
                definition.uses += 1;
                Some(definition.target)
            }
            None => {
                self.unresolved.push(Unresolved {
                    kind,
                    name: name.text.clone(),
                    span: name.span,
                    definitions_before: self.index.definitions.len(),
                });
                None
            }
        }
    }

    pub fn is_defined(&self, kind: NameKind, name: &str) -> bool {
        self.table(kind).contains_key(name)
    }

    /// Reports every use that found no definition.
    pub fn finish(self, diagnostics: &mut Vec<Diagnostic>) -> NameIndex {
        let index = self.index;
        for unresolved in &self.unresolved {
            let same =
                |d: &&Definition| d.target.kind() == unresolved.kind && d.name == unresolved.name;
            let later = index.definitions[unresolved.definitions_before..]
                .iter()
                .find(same);
            let diagnostic = match later {
                Some(definition) => Diagnostic::error(
                    "used-before-definition",
                    unresolved.span,
                    format!(
                        "{} `{}` is used before it is defined",
                        unresolved.kind.noun(),
                        unresolved.name
                    ),
                )
                .with_label("used here")
                .with_related(definition.span, "defined here, later")
                .with_note("rayshade reads the file once, from the top: move the definition above this use"),
                None => {
                    let known = index.definitions[..unresolved.definitions_before]
                        .iter()
                        .filter(|d| d.target.kind() == unresolved.kind)
                        .map(|d| &*d.name);
                    let suggestion = if unresolved.kind == NameKind::Variable {
                        raykit_diagnostics::closest_match(&unresolved.name, known.chain(PREDEFINED_VARIABLES))
                    } else {
                        raykit_diagnostics::closest_match(&unresolved.name, known)
                    };
                    let name = ast::Name {
                        text: unresolved.name.clone(),
                        span: unresolved.span,
                    };
                    undefined_name(unresolved.kind.noun(), &name, suggestion)
                }
            };
            diagnostics.push(diagnostic);
        }
        index
    }
}

/// `no surface named `redd``, with a fix when a close name exists.
pub(crate) fn undefined_name(noun: &str, name: &ast::Name, suggestion: Option<&str>) -> Diagnostic {
    let diagnostic = Diagnostic::error(
        "undefined-name",
        name.span,
        format!("no {noun} named `{}`", name.text),
    );
    match suggestion {
        Some(suggestion) => diagnostic.with_suggestion(name.span, &name.text, suggestion),
        None => diagnostic,
    }
}
