//! Locating a code item or a test at its definition in a Rust source file, with `syn`.
//!
//! A file is parsed once into its syntax tree; every item keeps its span (lines, through
//! `proc-macro2`'s `span-locations`). An item's [`Region`] is its own text: the contiguous
//! block of comment lines directly above it, its attributes and doc comments, its signature
//! and its body, and nothing of its neighbours.
//!
//! Tests written inside `proptest! { ... }` are not items to `syn` (a macro's body is tokens),
//! so the macro's token stream is read as the sequence proptest accepts: attributes
//! (`#[test]`, doc comments, which the tokenizer turns into `#[doc = "..."]`), then
//! `fn name(args) [-> T] { body }`. The tokens keep their spans, so such a test has a region
//! like any other item; no text outside the macro's tokens is guessed at.

use super::marker::marker;
use super::schema::Id;
use proc_macro2::{Delimiter, Span, TokenStream, TokenTree};
use syn::spanned::Spanned;
use syn::{ImplItem, Item, TraitItem, Type};

/// Lines `first..=last` (1-based) of a file: an item's own text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    /// The first line of the comment block above the item (or of the item, if none).
    pub first: usize,
    /// The first line of the item itself (its first attribute or doc comment).
    pub item: usize,
    /// The item's last line.
    pub last: usize,
}

/// A parsed Rust source file.
pub struct SourceFile {
    text: String,
    syntax: syn::File,
}

impl SourceFile {
    /// Parses `text` as a Rust file.
    ///
    /// # Errors
    /// The `syn` error (with its line) if it is not valid Rust.
    pub fn parse(text: &str) -> Result<Self, syn::Error> {
        Ok(SourceFile {
            text: text.to_string(),
            syntax: syn::parse_file(text)?,
        })
    }

    /// The text of the file.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The text of `region`, line by line.
    pub fn lines(&self, region: Region) -> impl Iterator<Item = &str> {
        self.text
            .lines()
            .skip(region.first - 1)
            .take(region.last + 1 - region.first)
    }

    /// The IDs of the well-formed markers in `region`.
    pub fn markers(&self, region: Region) -> Vec<Id> {
        self.lines(region).filter_map(marker).collect()
    }

    /// The region of `span`, extended upward over the contiguous comment lines above it.
    fn region(&self, start: Span, end: Span) -> Region {
        let lines: Vec<&str> = self.text.lines().collect();
        let item = start.start().line.max(1);
        let last = end.end().line.max(item);
        let mut first = item;
        while first > 1 && lines[first - 2].trim_start().starts_with("//") {
            first -= 1;
        }
        Region { first, item, last }
    }

    /// Every definition of the code item `path` (`["Type", "method"]`), nested exactly as the
    /// path says: `Item` at the top level of the file; `module::...` inside an inline module;
    /// `Type::item` an associated item of an `impl Type` or `impl Trait for Type` (any generic
    /// arguments); `Trait::item` an item of `trait Trait`.
    pub fn find_item(&self, path: &[String]) -> Vec<Region> {
        let mut spans = Vec::new();
        find_in(&self.syntax.items, path, &mut spans);
        spans.into_iter().map(|s| self.region(s, s)).collect()
    }

    /// Every test fn `name` of the file: a fn with `#[test]`, at the top level, in an inline
    /// module (`mod tests`) or in a `proptest!` block.
    pub fn find_tests(&self, name: &str) -> Vec<Region> {
        let mut spans = Vec::new();
        tests_in(&self.syntax.items, name, &mut spans);
        spans
            .into_iter()
            .map(|(start, end)| self.region(start, end))
            .collect()
    }
}

/// The name an item defines, if it is one a code path can name.
fn item_name(item: &Item) -> Option<&syn::Ident> {
    match item {
        Item::Fn(i) => Some(&i.sig.ident),
        Item::Struct(i) => Some(&i.ident),
        Item::Enum(i) => Some(&i.ident),
        Item::Union(i) => Some(&i.ident),
        Item::Trait(i) => Some(&i.ident),
        Item::TraitAlias(i) => Some(&i.ident),
        Item::Type(i) => Some(&i.ident),
        Item::Const(i) => Some(&i.ident),
        Item::Static(i) => Some(&i.ident),
        Item::Mod(i) => Some(&i.ident),
        Item::Macro(i) => i.ident.as_ref(),
        _ => None,
    }
}

/// The name of the type an impl is for: the last segment of its path (`Foo` of `Foo<G>`).
fn type_name(ty: &Type) -> Option<&syn::Ident> {
    match ty {
        Type::Path(p) => p.path.segments.last().map(|s| &s.ident),
        Type::Reference(r) => type_name(&r.elem),
        Type::Paren(p) => type_name(&p.elem),
        Type::Group(g) => type_name(&g.elem),
        _ => None,
    }
}

fn impl_item_name(item: &ImplItem) -> Option<&syn::Ident> {
    match item {
        ImplItem::Fn(i) => Some(&i.sig.ident),
        ImplItem::Const(i) => Some(&i.ident),
        ImplItem::Type(i) => Some(&i.ident),
        _ => None,
    }
}

fn trait_item_name(item: &TraitItem) -> Option<&syn::Ident> {
    match item {
        TraitItem::Fn(i) => Some(&i.sig.ident),
        TraitItem::Const(i) => Some(&i.ident),
        TraitItem::Type(i) => Some(&i.ident),
        _ => None,
    }
}

fn find_in(items: &[Item], path: &[String], out: &mut Vec<Span>) {
    let Some((head, rest)) = path.split_first() else {
        return;
    };
    for item in items {
        if rest.is_empty() {
            if item_name(item).is_some_and(|n| n == head) {
                out.push(item.span());
            }
            continue;
        }
        match item {
            Item::Mod(m) if m.ident == head => {
                if let Some((_, inner)) = &m.content {
                    find_in(inner, rest, out);
                }
            }
            Item::Impl(i)
                if rest.len() == 1 && type_name(&i.self_ty).is_some_and(|n| n == head) =>
            {
                out.extend(
                    i.items
                        .iter()
                        .filter(|x| impl_item_name(x).is_some_and(|n| n == &rest[0]))
                        .map(Spanned::span),
                );
            }
            Item::Trait(t) if rest.len() == 1 && t.ident == head => {
                out.extend(
                    t.items
                        .iter()
                        .filter(|x| trait_item_name(x).is_some_and(|n| n == &rest[0]))
                        .map(Spanned::span),
                );
            }
            _ => {}
        }
    }
}

fn tests_in(items: &[Item], name: &str, out: &mut Vec<(Span, Span)>) {
    for item in items {
        match item {
            Item::Fn(f)
                if f.sig.ident == name && f.attrs.iter().any(|a| a.path().is_ident("test")) =>
            {
                out.push((f.span(), f.span()));
            }
            Item::Mod(m) => {
                if let Some((_, inner)) = &m.content {
                    tests_in(inner, name, out);
                }
            }
            Item::Macro(m)
                if m.mac
                    .path
                    .segments
                    .last()
                    .is_some_and(|s| s.ident == "proptest") =>
            {
                out.extend(proptest_tests(m.mac.tokens.clone(), name));
            }
            _ => {}
        }
    }
}

/// Whether `tt` is the punctuation `c`.
fn is_punct(tt: Option<&TokenTree>, c: char) -> bool {
    matches!(tt, Some(TokenTree::Punct(p)) if p.as_char() == c)
}

/// The bracketed group of an attribute (`#[...]`), if `tt` is one.
fn bracket(tt: Option<&TokenTree>) -> Option<&proc_macro2::Group> {
    match tt {
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Bracket => Some(g),
        _ => None,
    }
}

/// The test fns `name` in the body of a `proptest! { ... }` block: the span of each one's
/// first attribute and of its body.
fn proptest_tests(tokens: TokenStream, name: &str) -> Vec<(Span, Span)> {
    let tts: Vec<TokenTree> = tokens.into_iter().collect();
    let mut found = Vec::new();
    let (mut start, mut is_test) = (None::<Span>, false);
    let mut i = 0;
    while i < tts.len() {
        if is_punct(tts.get(i), '#') {
            // `#![proptest_config(...)]`: an inner attribute of the block, not of a test.
            if is_punct(tts.get(i + 1), '!') && bracket(tts.get(i + 2)).is_some() {
                i += 3;
                continue;
            }
            if let Some(group) = bracket(tts.get(i + 1)) {
                start.get_or_insert(tts[i].span());
                let attr: Vec<String> = group.stream().into_iter().map(|t| t.to_string()).collect();
                is_test |= attr == ["test"];
                i += 2;
                continue;
            }
        }
        let fn_name = match (tts.get(i), tts.get(i + 1)) {
            (Some(TokenTree::Ident(kw)), Some(TokenTree::Ident(n))) if kw == "fn" => Some(n),
            _ => None,
        };
        if let Some(fn_name) = fn_name {
            let body = tts[i + 2..].iter().position(
                |t| matches!(t, TokenTree::Group(g) if g.delimiter() == Delimiter::Brace),
            );
            let Some(body) = body.map(|k| i + 2 + k) else {
                break;
            };
            if is_test && fn_name == name {
                found.push((start.unwrap_or(tts[i].span()), tts[body].span()));
            }
            (start, is_test) = (None, false);
            i = body + 1;
            continue;
        }
        // Anything else (a visibility, `async`) ends no attribute run unless it is a
        // separator between items.
        if is_punct(tts.get(i), ';') {
            (start, is_test) = (None, false);
        }
        i += 1;
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str = "\
//! A file.

/// Foo.
pub struct Foo;

impl Foo {
    /// bar of Foo.
    pub fn bar(&self) {}
}

// A comment that belongs to Baz.
pub struct Baz<G>(G);

impl<G: Clone> Iterator for Baz<G> {
    type Item = G;
    fn next(&mut self) -> Option<G> {
        None
    }
}

impl<G> Baz<G> {
    pub fn qux(&self) {}
}

pub trait Tr {
    fn m(&self);
}

pub const C: f64 = 1.0;

pub mod inner {
    pub fn deep() {}
}

#[cfg(test)]
mod tests {
    /// unit
    #[test]
    fn unit() {}
    fn helper() {}
}

proptest! {
    #![proptest_config(Config::default())]

    /// the first
    #[test]
    fn prop_a(x in 0..3u8, v in vec(any::<f64>(), 1..=3)) -> () {
        let y = { x };
    }

    #[test]
    fn prop_b(x in 0..3u8) {
        // in prop_b
    }
}
";

    fn path(p: &str) -> Vec<String> {
        p.split("::").map(String::from).collect()
    }

    fn lines_of(src: &SourceFile, p: &str) -> Vec<(usize, usize, usize)> {
        src.find_item(&path(p))
            .iter()
            .map(|r| (r.first, r.item, r.last))
            .collect()
    }

    #[test]
    fn items_are_found_where_the_path_nests_them() {
        let src = SourceFile::parse(SRC).unwrap();
        assert_eq!(lines_of(&src, "Foo"), [(3, 3, 4)]);
        assert_eq!(lines_of(&src, "Foo::bar"), [(7, 7, 8)]);
        // The comment right above is the item's; the blank line above it ends the block.
        assert_eq!(lines_of(&src, "Baz"), [(11, 12, 12)]);
        assert_eq!(lines_of(&src, "Baz::next"), [(16, 16, 18)]);
        assert_eq!(lines_of(&src, "Baz::Item"), [(15, 15, 15)]);
        assert_eq!(lines_of(&src, "Baz::qux"), [(22, 22, 22)]);
        assert_eq!(lines_of(&src, "Tr::m"), [(26, 26, 26)]);
        assert_eq!(lines_of(&src, "C"), [(29, 29, 29)]);
        assert_eq!(lines_of(&src, "inner::deep"), [(32, 32, 32)]);
        // Segments that exist, but not nested as written.
        for wrong in [
            "Foo::qux",
            "Baz::bar",
            "bar",
            "deep",
            "Tr::bar",
            "inner::Foo",
            "Foo::bar::x",
        ] {
            assert!(lines_of(&src, wrong).is_empty(), "{wrong} was found");
        }
    }

    #[test]
    fn tests_are_found_in_modules_and_proptest_blocks() {
        let src = SourceFile::parse(SRC).unwrap();
        let regions = |n: &str| {
            src.find_tests(n)
                .iter()
                .map(|r| (r.item, r.last))
                .collect::<Vec<_>>()
        };
        assert_eq!(regions("unit"), [(37, 39)]);
        assert!(regions("helper").is_empty(), "not a #[test]");
        assert_eq!(regions("prop_a"), [(46, 50)]);
        assert_eq!(regions("prop_b"), [(52, 55)]);
        let b = src.find_tests("prop_b")[0];
        assert!(src.lines(b).any(|l| l.contains("in prop_b")));
        assert!(!src.lines(b).any(|l| l.contains("prop_a")));
    }
}
