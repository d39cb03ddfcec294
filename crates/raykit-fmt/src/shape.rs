//! What the layout engine knows of the grammar (GRAMMAR.md): which
//! keywords start items, which start continuation clauses, how many values
//! a surface component takes and how vertex-heavy primitives group their
//! numbers. Nothing here decides meaning; a wrong guess only costs layout.

use raykit_lexer::TokenKind;

/// Keywords that begin an item of a file or an aggregate body. `end` is
/// handled by the aggregate it closes.
pub(crate) fn starts_item(kind: TokenKind) -> bool {
    use TokenKind::*;
    matches!(
        kind,
        KwEyep
            | KwLookp
            | KwUp
            | KwFov
            | KwAperture
            | KwFocaldist
            | KwEyesep
            | KwScreen
            | KwResolution
            | KwWindow
            | KwCrop
            | KwReport
            | KwMaxdepth
            | KwSample
            | KwFilter
            | KwContrast
            | KwCutoff
            | KwBackground
            | KwShadowtransp
            | KwOutfile
            | KwFrames
            | KwStarttime
            | KwShutter
            | KwFramelength
            | KwPrint
            | KwDefine
            | KwLight
            | KwAtmosphere
            | KwSurface
            | KwApplysurf
            | KwName
            | KwObject
    ) || is_aggregate(kind)
        || is_primitive(kind)
}

pub(crate) fn is_aggregate(kind: TokenKind) -> bool {
    use TokenKind::*;
    matches!(kind, KwList | KwGrid | KwUnion | KwIntersect | KwDifference)
}

pub(crate) fn is_primitive(kind: TokenKind) -> bool {
    use TokenKind::*;
    matches!(
        kind,
        KwSphere
            | KwBox
            | KwPlane
            | KwDisc
            | KwCylinder
            | KwCone
            | KwTorus
            | KwTriangle
            | KwTriangleuv
            | KwPolygon
            | KwPoly
            | KwBlob
            | KwHeightfield
    )
}

pub(crate) fn is_transform(kind: TokenKind) -> bool {
    use TokenKind::*;
    matches!(kind, KwTranslate | KwScale | KwRotate | KwTransform)
}

/// Options of a texture that start a line of their own.
pub(crate) fn is_image_option(kind: TokenKind) -> bool {
    use TokenKind::*;
    matches!(
        kind,
        KwComponent | KwRange | KwSmooth | KwTextsurf | KwTile | KwMap
    )
}

/// How many values a surface component takes; `None` for any other kind.
pub(crate) fn component_arity(kind: TokenKind) -> Option<usize> {
    use TokenKind::*;
    Some(match kind {
        KwAmbient | KwDiffuse | KwSpecular | KwBody => 3,
        KwSpecpow | KwReflect | KwReflective | KwTransp | KwTransparent | KwIndex | KwExtinct => 1,
        // Translucency, colour, specular exponent.
        KwTranslu | KwTranslucency => 5,
        KwNoshadow => 0,
        _ => return None,
    })
}

/// How a vertex-heavy primitive's numbers go onto lines.
#[derive(Clone, Copy, Debug)]
pub(crate) enum VertexLines {
    /// Three vertices, or three vertex + normal pairs (Phong).
    Triangle,
    /// Vertex, normal and uv, three times.
    TriangleUv,
    Polygon,
    /// A threshold, then strength, radius and centre per element.
    Blob,
}

pub(crate) fn vertex_lines(kind: TokenKind) -> Option<VertexLines> {
    use TokenKind::*;
    match kind {
        KwTriangle => Some(VertexLines::Triangle),
        KwTriangleuv => Some(VertexLines::TriangleUv),
        KwPolygon | KwPoly => Some(VertexLines::Polygon),
        KwBlob => Some(VertexLines::Blob),
        _ => None,
    }
}

impl VertexLines {
    /// For `count` values: how many lead values stay on the current line,
    /// and how many values go on each line after them. `None` when the
    /// count fits no form of the primitive (a macro may hide some), which
    /// keeps them all on one line.
    pub(crate) fn grouping(self, count: usize) -> Option<(usize, usize)> {
        match self {
            VertexLines::Triangle if count == 9 => Some((0, 3)),
            VertexLines::Triangle if count == 18 => Some((0, 6)),
            VertexLines::TriangleUv if count == 24 => Some((0, 8)),
            VertexLines::Polygon if count >= 9 && count.is_multiple_of(3) => Some((0, 3)),
            VertexLines::Blob if count >= 6 && (count - 1).is_multiple_of(5) => Some((1, 5)),
            _ => None,
        }
    }
}
