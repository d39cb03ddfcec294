//! The keyword-led layout engine: decides, for every significant token,
//! whether it touches the previous one, follows it after a space, or starts
//! a new line (and at what depth). It also finds the items, so that an item
//! the parser (or the engine itself) cannot make sense of is kept as
//! written.

use std::ops::Range;

use raykit_lexer::TokenKind;

use crate::atoms::{atoms, Atom, AtomKind};
use crate::shape::{
    component_arity, is_aggregate, is_image_option, is_primitive, is_transform, starts_item,
    vertex_lines, VertexLines,
};

/// What goes between a significant token and the one before it.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Break {
    /// They touch in the source (`-1`, `(a+b)`, `EXPAND(0.7)`) and keep
    /// touching.
    Join,
    /// One space. A comment or directive in between that forces a line
    /// break indents the token to `hang`.
    Space { hang: u16 },
    /// A new line indented `depth` levels. Only `between_items` lines keep
    /// a blank line the source had before them.
    Line { depth: u16, between_items: bool },
}

/// The layout of one file, over its significant tokens.
pub(crate) struct Layout {
    /// One per significant token.
    pub breaks: Vec<Break>,
    /// Significant-token ranges emitted exactly as written: sorted and
    /// disjoint.
    pub verbatim: Vec<Range<u32>>,
    atoms: Vec<Atom>,
    /// The innermost item each atom belongs to.
    owner: Vec<u32>,
    /// Each item's atoms. An aggregate's range holds its body.
    items: Vec<Range<u32>>,
}

impl Layout {
    /// The significant tokens of the innermost item holding token `sig`.
    pub fn item_around(&self, sig: u32) -> Range<u32> {
        self.item_tokens(self.owner[self.atom_of(sig)])
    }

    fn item_tokens(&self, item: u32) -> Range<u32> {
        let atoms = &self.items[item as usize];
        self.atoms[atoms.start as usize].first..self.atoms[atoms.end as usize - 1].end
    }

    fn atom_of(&self, sig: u32) -> usize {
        self.atoms
            .partition_point(|atom| atom.end <= sig)
            .min(self.atoms.len() - 1)
    }
}

/// How a significant token stands to the one before it in the source.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Gap {
    /// No trivia between them.
    Touching,
    Trivia,
    /// A directive line between them.
    Directive,
}

/// Lays out the significant tokens `kinds`, each with its [`Gap`] to the
/// one before. Items the engine cannot place are already kept as written;
/// [`Layout::keep_as_written`] adds those the parser rejects.
pub(crate) fn layout(kinds: &[TokenKind], gaps: &[Gap]) -> Layout {
    let joined: Vec<bool> = gaps.iter().map(|gap| *gap == Gap::Touching).collect();
    let atoms = atoms(kinds, &joined);
    let mut engine = Engine {
        atoms: &atoms,
        joined: &joined,
        gaps,
        breaks: vec![Break::Join; kinds.len()],
        owner: vec![0; atoms.len()],
        items: Vec::new(),
        unparsable: Vec::new(),
    };
    engine.run();
    let Engine {
        breaks,
        owner,
        items,
        mut unparsable,
        ..
    } = engine;
    for (atom, item) in atoms.iter().zip(&owner) {
        if atom.kind == AtomKind::Broken {
            unparsable.push(*item);
        }
    }
    let mut layout = Layout {
        breaks,
        verbatim: Vec::new(),
        atoms,
        owner,
        items,
    };
    layout.verbatim = layout.item_ranges(&unparsable);
    layout
}

impl Layout {
    /// Keeps the items holding `syntax_errors` (significant-token indices
    /// where the parser failed) as written.
    pub fn keep_as_written(&mut self, syntax_errors: &[u32]) {
        if syntax_errors.is_empty() || self.atoms.is_empty() {
            return;
        }
        let items: Vec<u32> = syntax_errors
            .iter()
            .map(|&sig| self.owner[self.atom_of(sig)])
            .collect();
        let mut ranges = self.item_ranges(&items);
        ranges.append(&mut self.verbatim);
        self.verbatim = merged_ranges(ranges);
    }

    fn item_ranges(&self, items: &[u32]) -> Vec<Range<u32>> {
        merged_ranges(items.iter().map(|&item| self.item_tokens(item)).collect())
    }
}

/// Aggregates nested deeper than this are indented no further: a file of
/// 100,000 nested lists would otherwise grow to gigabytes of indentation.
const MAX_INDENT_DEPTH: usize = 64;

/// The indentation of a line inside `open` aggregates.
fn indent_depth(open: usize) -> u16 {
    open.min(MAX_INDENT_DEPTH) as u16
}

/// Sorts `ranges` and drops each one inside another. Ranges come from
/// items, which nest or are disjoint, so no two overlap partially.
fn merged_ranges(mut ranges: Vec<Range<u32>>) -> Vec<Range<u32>> {
    ranges.sort_by_key(|range| (range.start, std::cmp::Reverse(range.end)));
    let mut merged: Vec<Range<u32>> = Vec::with_capacity(ranges.len());
    for range in ranges {
        match merged.last_mut() {
            Some(last) if range.start < last.end => last.end = last.end.max(range.end),
            _ => merged.push(range),
        }
    }
    merged
}

struct Engine<'a> {
    atoms: &'a [Atom],
    joined: &'a [bool],
    gaps: &'a [Gap],
    breaks: Vec<Break>,
    owner: Vec<u32>,
    items: Vec<Range<u32>>,
    /// Items to keep as written.
    unparsable: Vec<u32>,
}

impl Engine<'_> {
    fn kind(&self, atom: usize) -> Option<AtomKind> {
        self.atoms.get(atom).map(|atom| atom.kind)
    }

    fn keyword(&self, atom: usize) -> Option<TokenKind> {
        match self.kind(atom) {
            Some(AtomKind::Keyword(kind)) => Some(kind),
            _ => None,
        }
    }

    /// Top-level items and aggregate bodies. Open aggregates are a stack,
    /// not recursion, so nesting depth costs no native stack.
    fn run(&mut self) {
        let mut open: Vec<u32> = Vec::new();
        let mut at = 0;
        while at < self.atoms.len() {
            let depth = indent_depth(open.len());
            at = match self.kind(at) {
                Some(AtomKind::Keyword(TokenKind::KwEnd)) if !open.is_empty() => {
                    let aggregate = open.pop().unwrap_or_default();
                    let depth = indent_depth(open.len());
                    self.new_line(at, depth, true, aggregate);
                    // What follows `end` is the aggregate's instance clauses.
                    let end = self.boundary(at + 1);
                    self.clauses(at + 1, end, depth, depth, aggregate);
                    self.items[aggregate as usize].end = end as u32;
                    end
                }
                Some(AtomKind::Keyword(kind)) if starts_item(kind) => {
                    self.item(at, true, depth, &mut open)
                }
                Some(AtomKind::Call | AtomKind::Name) if self.is_macro_item(at) => {
                    self.macro_item(at, depth)
                }
                _ => self.unparsable_run(at, depth, !open.is_empty()),
            };
        }
        // An aggregate never closed: everything from its head on is kept.
        if let Some(&outermost) = open.first() {
            self.items[outermost as usize].end = self.atoms.len() as u32;
            self.unparsable.push(outermost);
        }
    }

    fn new_item(&mut self, first: usize) -> u32 {
        self.items.push(first as u32..first as u32 + 1);
        (self.items.len() - 1) as u32
    }

    fn finish_item(&mut self, item: u32, end: usize) -> usize {
        self.items[item as usize].end = end as u32;
        end
    }

    fn place(&mut self, atom: usize, first_break: Break, line_depth: u16, item: u32) {
        self.owner[atom] = item;
        let Atom { first, end, .. } = self.atoms[atom];
        let hang = Break::Space {
            hang: line_depth + 1,
        };
        let keep_touching = |token: u32| {
            if self.joined[token as usize] {
                Break::Join
            } else {
                hang
            }
        };
        self.breaks[first as usize] = match first_break {
            Break::Space { .. } if self.joined[first as usize] => Break::Join,
            other => other,
        };
        for token in first + 1..end {
            self.breaks[token as usize] = keep_touching(token);
        }
    }

    /// `atom` continues a line indented `line_depth` levels.
    fn same_line(&mut self, atom: usize, line_depth: u16, item: u32) {
        let brk = Break::Space {
            hang: line_depth + 1,
        };
        self.place(atom, brk, line_depth, item);
    }

    fn new_line(&mut self, atom: usize, depth: u16, between_items: bool, item: u32) {
        let brk = Break::Line {
            depth,
            between_items,
        };
        self.place(atom, brk, depth, item);
    }

    /// Whether a directive line stands before atom `at`. An item never
    /// runs on past one: what a `#if` branch holds is placed, or kept as
    /// written, on its own.
    fn after_directive(&self, at: usize) -> bool {
        self.atoms
            .get(at)
            .is_some_and(|atom| self.gaps[atom.first as usize] == Gap::Directive)
    }

    /// The first atom from `from` on that starts an item, is an `end` or
    /// follows a directive line.
    fn boundary(&self, from: usize) -> usize {
        (from..self.atoms.len())
            .find(|&at| {
                self.after_directive(at)
                    || self
                        .keyword(at)
                        .is_some_and(|kind| starts_item(kind) || kind == TokenKind::KwEnd)
            })
            .unwrap_or(self.atoms.len())
    }

    fn is_clause_start(&self, at: usize) -> bool {
        self.keyword(at)
            .is_some_and(|kind| is_transform(kind) || kind == TokenKind::KwTexture)
    }

    /// A macro use where an item goes (`POST(-3, 2.5)` in showcase.ray):
    /// a call, or a bare name that nothing but an item, an `end` or the
    /// object's clauses follows.
    fn is_macro_item(&self, at: usize) -> bool {
        match self.kind(at) {
            Some(AtomKind::Call) => true,
            _ => match self.kind(at + 1) {
                None => true,
                Some(AtomKind::Keyword(kind)) => {
                    starts_item(kind) || kind == TokenKind::KwEnd || self.is_clause_start(at + 1)
                }
                Some(_) => false,
            },
        }
    }

    fn macro_item(&mut self, at: usize, depth: u16) -> usize {
        let item = self.new_item(at);
        self.new_line(at, depth, true, item);
        let end = if self.is_clause_start(at + 1) {
            let end = self.boundary(at + 1);
            self.clauses(at + 1, end, depth, depth, item);
            end
        } else {
            at + 1
        };
        self.finish_item(item, end)
    }

    /// Atoms that start no item where one must start: kept as written up
    /// to the next thing that can start one.
    fn unparsable_run(&mut self, at: usize, depth: u16, in_aggregate: bool) -> usize {
        let item = self.new_item(at);
        self.new_line(at, depth, true, item);
        let mut end = at + 1;
        while let Some(kind) = self.kind(end) {
            let starts = self.after_directive(end)
                || match kind {
                    AtomKind::Keyword(TokenKind::KwEnd) => in_aggregate,
                    AtomKind::Keyword(kind) => starts_item(kind),
                    AtomKind::Call => true,
                    _ => false,
                };
            if starts {
                break;
            }
            self.same_line(end, depth, item);
            end += 1;
        }
        self.unparsable.push(item);
        self.finish_item(item, end)
    }

    /// The item whose keyword is atom `at`; returns the atom after it. An
    /// aggregate's head is pushed on `open` and its body left to `run`.
    fn item(&mut self, at: usize, on_new_line: bool, depth: u16, open: &mut Vec<u32>) -> usize {
        let item = self.new_item(at);
        if on_new_line {
            self.new_line(at, depth, true, item);
        } else {
            // After `name x`; a comment that ends that line puts the
            // object on the next at the item's own depth.
            self.place(at, Break::Space { hang: depth }, depth, item);
        }
        let Some(kind) = self.keyword(at) else {
            return self.finish_item(item, at + 1);
        };
        let mut next = at + 1;
        if is_aggregate(kind) {
            // `grid`'s cell counts share the head line.
            while !self.after_directive(next)
                && matches!(self.kind(next), Some(kind) if !matches!(kind, AtomKind::Keyword(_)))
            {
                self.same_line(next, depth, item);
                next += 1;
            }
            open.push(item);
            return self.finish_item(item, next);
        }
        let takes_name = matches!(kind, TokenKind::KwName | TokenKind::KwSurface);
        if takes_name && self.kind(next) == Some(AtomKind::Name) {
            self.same_line(next, depth, item);
            next += 1;
        }
        if kind == TokenKind::KwFilter
            && matches!(
                self.keyword(next),
                Some(TokenKind::KwBox | TokenKind::KwGauss)
            )
        {
            self.same_line(next, depth, item);
            next += 1;
        }
        if kind == TokenKind::KwName && !self.after_directive(next) {
            // The named object shares the `name` line and is an item of
            // its own.
            if let Some(object) = self.keyword(next) {
                if starts_item(object) && object != TokenKind::KwName {
                    self.finish_item(item, next);
                    return self.item(next, false, depth, open);
                }
            }
        }
        let end = self.boundary(next);
        let bears_surface = is_primitive(kind)
            || matches!(
                kind,
                TokenKind::KwSurface | TokenKind::KwApplysurf | TokenKind::KwObject
            );
        if bears_surface {
            self.surface_bearer(next, end, depth, item, vertex_lines(kind));
        } else {
            self.clauses(next, end, depth, depth, item);
        }
        self.finish_item(item, end)
    }

    /// The rest of an item that carries a surface: an optional surface
    /// name, the surface's components (one per line when there are
    /// several), the primitive's numbers, then the clauses.
    fn surface_bearer(
        &mut self,
        mut at: usize,
        end: usize,
        depth: u16,
        item: u32,
        vertices: Option<VertexLines>,
    ) {
        if at < end
            && matches!(
                self.kind(at),
                Some(AtomKind::Name | AtomKind::Keyword(TokenKind::KwCursurf))
            )
        {
            self.same_line(at, depth, item);
            at += 1;
        }
        let (components_end, count) = self.surface_components(at, end);
        let split = count >= 2;
        let mut line_depth = depth;
        for atom in at..components_end {
            let is_component = self.keyword(atom).and_then(component_arity).is_some();
            if split && is_component {
                self.new_line(atom, depth + 1, false, item);
                line_depth = depth + 1;
            } else {
                self.same_line(atom, line_depth, item);
            }
        }
        let arguments_end = (components_end..end)
            .find(|&atom| self.is_clause_start(atom))
            .unwrap_or(end);
        let line_depth = self.arguments(
            components_end..arguments_end,
            depth,
            line_depth,
            vertices,
            item,
        );
        self.clauses(arguments_end, end, depth, line_depth, item);
    }

    /// Where the surface components from `at` end, and how many there are.
    /// Each takes at most its own count of values (GRAMMAR.md): an inline
    /// surface is followed by the primitive's numbers.
    fn surface_components(&self, mut at: usize, end: usize) -> (usize, usize) {
        let mut count = 0;
        while at < end {
            let Some(arity) = self.keyword(at).and_then(component_arity) else {
                break;
            };
            count += 1;
            at += 1;
            let mut taken = 0;
            while taken < arity
                && at < end
                && matches!(
                    self.kind(at),
                    Some(AtomKind::Value | AtomKind::Call | AtomKind::Name)
                )
            {
                at += 1;
                taken += 1;
            }
        }
        (at, count)
    }

    /// A primitive's own arguments. Vertex-heavy primitives get a line per
    /// vertex when the count fits their shape; the rest stay on one line,
    /// which is the current one unless the components went onto lines of
    /// their own (`line_depth` deeper than `depth`). Returns the depth of
    /// the line it ends on.
    fn arguments(
        &mut self,
        atoms: Range<usize>,
        depth: u16,
        line_depth: u16,
        vertices: Option<VertexLines>,
        item: u32,
    ) -> u16 {
        if atoms.is_empty() {
            return line_depth;
        }
        let components_split = line_depth > depth;
        let all_values = self.atoms[atoms.clone()]
            .iter()
            .all(|atom| atom.kind == AtomKind::Value);
        let grouping = vertices
            .filter(|_| all_values)
            .and_then(|shape| shape.grouping(atoms.len()));
        let (lead, per_line) = match grouping {
            Some(grouping) => grouping,
            None => (atoms.len(), atoms.len()),
        };
        let lead_depth = if components_split { depth + 1 } else { depth };
        for (index, atom) in atoms.enumerate() {
            if index < lead {
                if index == 0 && components_split {
                    self.new_line(atom, lead_depth, false, item);
                } else {
                    self.same_line(atom, lead_depth, item);
                }
            } else if (index - lead) % per_line == 0 {
                self.new_line(atom, depth + 1, false, item);
            } else {
                self.same_line(atom, depth + 1, item);
            }
        }
        if grouping.is_some() || components_split {
            depth + 1
        } else {
            depth
        }
    }

    /// Transforms and textures, each on a continuation line; a texture's
    /// own transforms and image options one level further in, since they
    /// apply to the texture, not the object.
    fn clauses(&mut self, from: usize, end: usize, depth: u16, mut line_depth: u16, item: u32) {
        let mut in_texture = false;
        for atom in from..end {
            let clause_depth = match self.keyword(atom) {
                Some(TokenKind::KwTexture) => {
                    in_texture = true;
                    Some(depth + 1)
                }
                Some(kind) if is_transform(kind) => Some(depth + 1 + u16::from(in_texture)),
                Some(kind) if in_texture && is_image_option(kind) => Some(depth + 2),
                _ => None,
            };
            match clause_depth {
                Some(clause_depth) => {
                    self.new_line(atom, clause_depth, false, item);
                    line_depth = clause_depth;
                }
                None => self.same_line(atom, line_depth, item),
            }
        }
    }
}
