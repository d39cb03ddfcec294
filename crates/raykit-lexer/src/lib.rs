//! The lexer: turns scene text into tokens, keeping whitespace, newlines
//! and comments as trivia so that every byte of the input belongs to exactly
//! one token. Built on logos; see GRAMMAR.md "Lexical structure".

use logos::Logos;

pub mod significant;

/// Every kind of token in a scene file. Keywords are reserved: a name can
/// never be spelled like one.
#[derive(Logos, Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub enum TokenKind {
    #[regex(r"[ \t\x0b\x0c]+")]
    Whitespace,
    #[regex(r"\r\n|\n|\r")]
    Newline,
    #[regex(r"/\*([^*]|\*+[^*/])*\*+/")]
    Comment,
    /// `/*` with no closing `*/`: the rest of the file.
    #[regex(r"/\*([^*]|\*+[^*/])*\**", priority = 0)]
    UnterminatedComment,
    /// A `#` and the rest of its line, including backslash-continued lines.
    #[regex(r"#([^\r\n\\]|\\(\r\n|\n|\r|[^\r\n]))*\\?")]
    Directive,
    #[regex(r"[0-9]+(\.[0-9]*)?([eE][+-]?[0-9]+)?")]
    #[regex(r"\.[0-9]+([eE][+-]?[0-9]+)?")]
    Number,
    #[regex(r"[a-zA-Z][a-zA-Z0-9._-]*")]
    Name,
    /// A path with at least one `/`, e.g. `../img/mandrill.rle`. A plain
    /// name is a [`TokenKind::Name`] even where a file name is expected.
    #[regex(r"//?(\.\.?/|[a-zA-Z][a-zA-Z0-9._-]*/)*[a-zA-Z][a-zA-Z0-9._-]*")]
    #[regex(r"(\.\.?/|[a-zA-Z][a-zA-Z0-9._-]*/)+[a-zA-Z][a-zA-Z0-9._-]*")]
    Filename,
    #[token("(")]
    LParen,
    #[token(")")]
    RParen,
    #[token(",")]
    Comma,
    #[token("+")]
    Plus,
    #[token("-")]
    Minus,
    #[token("*")]
    Star,
    #[token("/")]
    Slash,
    #[token("%")]
    Percent,
    #[token("^")]
    Caret,
    #[token("eyep")]
    KwEyep,
    #[token("lookp")]
    KwLookp,
    #[token("up")]
    KwUp,
    #[token("fov")]
    KwFov,
    #[token("aperture")]
    KwAperture,
    #[token("focaldist")]
    KwFocaldist,
    #[token("eyesep")]
    KwEyesep,
    #[token("screen")]
    KwScreen,
    #[token("resolution")]
    KwResolution,
    #[token("window")]
    KwWindow,
    #[token("crop")]
    KwCrop,
    #[token("report")]
    KwReport,
    #[token("verbose")]
    KwVerbose,
    #[token("quiet")]
    KwQuiet,
    #[token("maxdepth")]
    KwMaxdepth,
    #[token("sample")]
    KwSample,
    #[token("jitter")]
    KwJitter,
    #[token("nojitter")]
    KwNojitter,
    #[token("filter")]
    KwFilter,
    #[token("box")]
    KwBox,
    #[token("gauss")]
    KwGauss,
    #[token("contrast")]
    KwContrast,
    #[token("cutoff")]
    KwCutoff,
    #[token("background")]
    KwBackground,
    #[token("shadowtransp")]
    KwShadowtransp,
    #[token("outfile")]
    KwOutfile,
    #[token("frames")]
    KwFrames,
    #[token("starttime")]
    KwStarttime,
    #[token("shutter")]
    KwShutter,
    #[token("framelength")]
    KwFramelength,
    #[token("print")]
    KwPrint,
    #[token("define")]
    KwDefine,
    #[token("light")]
    KwLight,
    #[token("ambient")]
    KwAmbient,
    #[token("point")]
    KwPoint,
    #[token("directional")]
    KwDirectional,
    #[token("extended")]
    KwExtended,
    #[token("spot")]
    KwSpot,
    #[token("area")]
    KwArea,
    #[token("noshadow")]
    KwNoshadow,
    #[token("surface")]
    KwSurface,
    #[token("applysurf")]
    KwApplysurf,
    #[token("cursurf")]
    KwCursurf,
    #[token("diffuse")]
    KwDiffuse,
    #[token("specular")]
    KwSpecular,
    #[token("body")]
    KwBody,
    #[token("specpow")]
    KwSpecpow,
    #[token("reflect")]
    KwReflect,
    #[token("reflective")]
    KwReflective,
    #[token("transp")]
    KwTransp,
    #[token("transparent")]
    KwTransparent,
    #[token("index")]
    KwIndex,
    #[token("extinct")]
    KwExtinct,
    #[token("translu")]
    KwTranslu,
    #[token("translucency")]
    KwTranslucency,
    #[token("atmosphere")]
    KwAtmosphere,
    #[token("mist")]
    KwMist,
    #[token("fog")]
    KwFog,
    #[token("fogdeck")]
    KwFogdeck,
    #[token("name")]
    KwName,
    #[token("object")]
    KwObject,
    #[token("list")]
    KwList,
    #[token("grid")]
    KwGrid,
    #[token("union")]
    KwUnion,
    #[token("intersect")]
    KwIntersect,
    #[token("difference")]
    KwDifference,
    #[token("end")]
    KwEnd,
    #[token("sphere")]
    KwSphere,
    #[token("plane")]
    KwPlane,
    #[token("disc")]
    KwDisc,
    #[token("cylinder")]
    KwCylinder,
    #[token("cone")]
    KwCone,
    #[token("torus")]
    KwTorus,
    #[token("triangle")]
    KwTriangle,
    #[token("triangleuv")]
    KwTriangleuv,
    #[token("polygon")]
    KwPolygon,
    #[token("poly")]
    KwPoly,
    #[token("blob")]
    KwBlob,
    #[token("heightfield")]
    KwHeightfield,
    #[token("translate")]
    KwTranslate,
    #[token("scale")]
    KwScale,
    #[token("rotate")]
    KwRotate,
    #[token("transform")]
    KwTransform,
    #[token("texture")]
    KwTexture,
    #[token("checker")]
    KwChecker,
    #[token("blotch")]
    KwBlotch,
    #[token("bump")]
    KwBump,
    #[token("marble")]
    KwMarble,
    #[token("fbm")]
    KwFbm,
    #[token("fbmbump")]
    KwFbmbump,
    #[token("wood")]
    KwWood,
    #[token("gloss")]
    KwGloss,
    #[token("cloud")]
    KwCloud,
    #[token("sky")]
    KwSky,
    #[token("stripe")]
    KwStripe,
    #[token("windy")]
    KwWindy,
    #[token("mount")]
    KwMount,
    #[token("image")]
    KwImage,
    #[token("component")]
    KwComponent,
    #[token("range")]
    KwRange,
    #[token("smooth")]
    KwSmooth,
    #[token("textsurf")]
    KwTextsurf,
    #[token("tile")]
    KwTile,
    #[token("map")]
    KwMap,
    #[token("uv")]
    KwUv,
    #[token("spherical")]
    KwSpherical,
    #[token("cylindrical")]
    KwCylindrical,
    #[token("planar")]
    KwPlanar,
    /// A character that starts no token.
    Error,
}

/// All keywords, in the order of the grammar.
pub const KEYWORDS: &[TokenKind] = &[
    TokenKind::KwEyep,
    TokenKind::KwLookp,
    TokenKind::KwUp,
    TokenKind::KwFov,
    TokenKind::KwAperture,
    TokenKind::KwFocaldist,
    TokenKind::KwEyesep,
    TokenKind::KwScreen,
    TokenKind::KwResolution,
    TokenKind::KwWindow,
    TokenKind::KwCrop,
    TokenKind::KwReport,
    TokenKind::KwVerbose,
    TokenKind::KwQuiet,
    TokenKind::KwMaxdepth,
    TokenKind::KwSample,
    TokenKind::KwJitter,
    TokenKind::KwNojitter,
    TokenKind::KwFilter,
    TokenKind::KwBox,
    TokenKind::KwGauss,
    TokenKind::KwContrast,
    TokenKind::KwCutoff,
    TokenKind::KwBackground,
    TokenKind::KwShadowtransp,
    TokenKind::KwOutfile,
    TokenKind::KwFrames,
    TokenKind::KwStarttime,
    TokenKind::KwShutter,
    TokenKind::KwFramelength,
    TokenKind::KwPrint,
    TokenKind::KwDefine,
    TokenKind::KwLight,
    TokenKind::KwAmbient,
    TokenKind::KwPoint,
    TokenKind::KwDirectional,
    TokenKind::KwExtended,
    TokenKind::KwSpot,
    TokenKind::KwArea,
    TokenKind::KwNoshadow,
    TokenKind::KwSurface,
    TokenKind::KwApplysurf,
    TokenKind::KwCursurf,
    TokenKind::KwDiffuse,
    TokenKind::KwSpecular,
    TokenKind::KwBody,
    TokenKind::KwSpecpow,
    TokenKind::KwReflect,
    TokenKind::KwReflective,
    TokenKind::KwTransp,
    TokenKind::KwTransparent,
    TokenKind::KwIndex,
    TokenKind::KwExtinct,
    TokenKind::KwTranslu,
    TokenKind::KwTranslucency,
    TokenKind::KwAtmosphere,
    TokenKind::KwMist,
    TokenKind::KwFog,
    TokenKind::KwFogdeck,
    TokenKind::KwName,
    TokenKind::KwObject,
    TokenKind::KwList,
    TokenKind::KwGrid,
    TokenKind::KwUnion,
    TokenKind::KwIntersect,
    TokenKind::KwDifference,
    TokenKind::KwEnd,
    TokenKind::KwSphere,
    TokenKind::KwPlane,
    TokenKind::KwDisc,
    TokenKind::KwCylinder,
    TokenKind::KwCone,
    TokenKind::KwTorus,
    TokenKind::KwTriangle,
    TokenKind::KwTriangleuv,
    TokenKind::KwPolygon,
    TokenKind::KwPoly,
    TokenKind::KwBlob,
    TokenKind::KwHeightfield,
    TokenKind::KwTranslate,
    TokenKind::KwScale,
    TokenKind::KwRotate,
    TokenKind::KwTransform,
    TokenKind::KwTexture,
    TokenKind::KwChecker,
    TokenKind::KwBlotch,
    TokenKind::KwBump,
    TokenKind::KwMarble,
    TokenKind::KwFbm,
    TokenKind::KwFbmbump,
    TokenKind::KwWood,
    TokenKind::KwGloss,
    TokenKind::KwCloud,
    TokenKind::KwSky,
    TokenKind::KwStripe,
    TokenKind::KwWindy,
    TokenKind::KwMount,
    TokenKind::KwImage,
    TokenKind::KwComponent,
    TokenKind::KwRange,
    TokenKind::KwSmooth,
    TokenKind::KwTextsurf,
    TokenKind::KwTile,
    TokenKind::KwMap,
    TokenKind::KwUv,
    TokenKind::KwSpherical,
    TokenKind::KwCylindrical,
    TokenKind::KwPlanar,
];

impl TokenKind {
    pub fn is_trivia(self) -> bool {
        matches!(
            self,
            TokenKind::Whitespace
                | TokenKind::Newline
                | TokenKind::Comment
                | TokenKind::UnterminatedComment
        )
    }

    pub fn is_keyword(self) -> bool {
        self.keyword_text().is_some()
    }

    /// The spelling of a keyword; `None` for every other kind.
    pub fn keyword_text(self) -> Option<&'static str> {
        Some(match self {
            TokenKind::KwEyep => "eyep",
            TokenKind::KwLookp => "lookp",
            TokenKind::KwUp => "up",
            TokenKind::KwFov => "fov",
            TokenKind::KwAperture => "aperture",
            TokenKind::KwFocaldist => "focaldist",
            TokenKind::KwEyesep => "eyesep",
            TokenKind::KwScreen => "screen",
            TokenKind::KwResolution => "resolution",
            TokenKind::KwWindow => "window",
            TokenKind::KwCrop => "crop",
            TokenKind::KwReport => "report",
            TokenKind::KwVerbose => "verbose",
            TokenKind::KwQuiet => "quiet",
            TokenKind::KwMaxdepth => "maxdepth",
            TokenKind::KwSample => "sample",
            TokenKind::KwJitter => "jitter",
            TokenKind::KwNojitter => "nojitter",
            TokenKind::KwFilter => "filter",
            TokenKind::KwBox => "box",
            TokenKind::KwGauss => "gauss",
            TokenKind::KwContrast => "contrast",
            TokenKind::KwCutoff => "cutoff",
            TokenKind::KwBackground => "background",
            TokenKind::KwShadowtransp => "shadowtransp",
            TokenKind::KwOutfile => "outfile",
            TokenKind::KwFrames => "frames",
            TokenKind::KwStarttime => "starttime",
            TokenKind::KwShutter => "shutter",
            TokenKind::KwFramelength => "framelength",
            TokenKind::KwPrint => "print",
            TokenKind::KwDefine => "define",
            TokenKind::KwLight => "light",
            TokenKind::KwAmbient => "ambient",
            TokenKind::KwPoint => "point",
            TokenKind::KwDirectional => "directional",
            TokenKind::KwExtended => "extended",
            TokenKind::KwSpot => "spot",
            TokenKind::KwArea => "area",
            TokenKind::KwNoshadow => "noshadow",
            TokenKind::KwSurface => "surface",
            TokenKind::KwApplysurf => "applysurf",
            TokenKind::KwCursurf => "cursurf",
            TokenKind::KwDiffuse => "diffuse",
            TokenKind::KwSpecular => "specular",
            TokenKind::KwBody => "body",
            TokenKind::KwSpecpow => "specpow",
            TokenKind::KwReflect => "reflect",
            TokenKind::KwReflective => "reflective",
            TokenKind::KwTransp => "transp",
            TokenKind::KwTransparent => "transparent",
            TokenKind::KwIndex => "index",
            TokenKind::KwExtinct => "extinct",
            TokenKind::KwTranslu => "translu",
            TokenKind::KwTranslucency => "translucency",
            TokenKind::KwAtmosphere => "atmosphere",
            TokenKind::KwMist => "mist",
            TokenKind::KwFog => "fog",
            TokenKind::KwFogdeck => "fogdeck",
            TokenKind::KwName => "name",
            TokenKind::KwObject => "object",
            TokenKind::KwList => "list",
            TokenKind::KwGrid => "grid",
            TokenKind::KwUnion => "union",
            TokenKind::KwIntersect => "intersect",
            TokenKind::KwDifference => "difference",
            TokenKind::KwEnd => "end",
            TokenKind::KwSphere => "sphere",
            TokenKind::KwPlane => "plane",
            TokenKind::KwDisc => "disc",
            TokenKind::KwCylinder => "cylinder",
            TokenKind::KwCone => "cone",
            TokenKind::KwTorus => "torus",
            TokenKind::KwTriangle => "triangle",
            TokenKind::KwTriangleuv => "triangleuv",
            TokenKind::KwPolygon => "polygon",
            TokenKind::KwPoly => "poly",
            TokenKind::KwBlob => "blob",
            TokenKind::KwHeightfield => "heightfield",
            TokenKind::KwTranslate => "translate",
            TokenKind::KwScale => "scale",
            TokenKind::KwRotate => "rotate",
            TokenKind::KwTransform => "transform",
            TokenKind::KwTexture => "texture",
            TokenKind::KwChecker => "checker",
            TokenKind::KwBlotch => "blotch",
            TokenKind::KwBump => "bump",
            TokenKind::KwMarble => "marble",
            TokenKind::KwFbm => "fbm",
            TokenKind::KwFbmbump => "fbmbump",
            TokenKind::KwWood => "wood",
            TokenKind::KwGloss => "gloss",
            TokenKind::KwCloud => "cloud",
            TokenKind::KwSky => "sky",
            TokenKind::KwStripe => "stripe",
            TokenKind::KwWindy => "windy",
            TokenKind::KwMount => "mount",
            TokenKind::KwImage => "image",
            TokenKind::KwComponent => "component",
            TokenKind::KwRange => "range",
            TokenKind::KwSmooth => "smooth",
            TokenKind::KwTextsurf => "textsurf",
            TokenKind::KwTile => "tile",
            TokenKind::KwMap => "map",
            TokenKind::KwUv => "uv",
            TokenKind::KwSpherical => "spherical",
            TokenKind::KwCylindrical => "cylindrical",
            TokenKind::KwPlanar => "planar",
            _ => return None,
        })
    }

    /// The keyword spelled `text`, if it is one.
    pub fn keyword(text: &str) -> Option<TokenKind> {
        let mut lexer = TokenKind::lexer(text);
        match (lexer.next(), lexer.next()) {
            (Some(Ok(kind)), None) if kind.is_keyword() => Some(kind),
            _ => None,
        }
    }

    /// How a token of this kind is named in messages.
    pub fn describe(self) -> &'static str {
        match self {
            TokenKind::Whitespace => "whitespace",
            TokenKind::Newline => "a line break",
            TokenKind::Comment => "a comment",
            TokenKind::UnterminatedComment => "an unterminated comment",
            TokenKind::Directive => "a preprocessor line",
            TokenKind::Number => "a number",
            TokenKind::Name => "a name",
            TokenKind::Filename => "a file name",
            TokenKind::LParen => "`(`",
            TokenKind::RParen => "`)`",
            TokenKind::Comma => "`,`",
            TokenKind::Plus => "`+`",
            TokenKind::Minus => "`-`",
            TokenKind::Star => "`*`",
            TokenKind::Slash => "`/`",
            TokenKind::Percent => "`%`",
            TokenKind::Caret => "`^`",
            TokenKind::Error => "an unexpected character",
            _ => "a keyword",
        }
    }
}

/// A token: its kind and the byte range `start..start + len` of its text.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Token {
    pub kind: TokenKind,
    pub start: u32,
    pub len: u32,
}

impl Token {
    /// The token logos found at `range` of a text that starts at `base`.
    #[inline]
    pub(crate) fn lexed(
        kind: Result<TokenKind, ()>,
        range: std::ops::Range<usize>,
        base: u32,
    ) -> Token {
        Token {
            kind: kind.unwrap_or(TokenKind::Error),
            start: base + range.start as u32,
            len: (range.end - range.start) as u32,
        }
    }

    pub fn end(&self) -> u32 {
        self.start + self.len
    }

    pub fn range(&self) -> std::ops::Range<usize> {
        self.start as usize..self.end() as usize
    }
}

/// Lexes `text` lazily, trivia included. Every byte lands in exactly one
/// token; bytes that start no token come out as [`TokenKind::Error`].
/// `base` is added to every offset (for re-lexing a part of a file).
pub fn lex(text: &str, base: u32) -> impl Iterator<Item = Token> + '_ {
    TokenKind::lexer(text)
        .spanned()
        .map(move |(kind, range)| Token::lexed(kind, range, base))
}

/// All tokens of `text`, trivia included: the lossless view for the
/// formatter and the language server.
pub fn tokenize(text: &str) -> Vec<Token> {
    lex(text, 0).collect()
}

#[cfg(test)]
mod tests;
