//! Textures (Guide, chapter 8), applied in the order written, each with its
//! own transformations. A texture follows the object it is written after:
//! it lives in that object's space, so it moves with the object.

use glam::DVec3;
use raykit_parser::ast::{
    self, Component, ImageOptionKind, MappingKind, SmolStr, TextureKind as AstTexture,
};
use raykit_span::Span;

use crate::build::Builder;
use crate::surfaces::SurfaceId;
use crate::transform::Transform;

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Mapping {
    pub kind: MappingKind,
    /// Origin, v (up) axis, u axis; `None`: the projection's defaults.
    pub axes: Option<[DVec3; 3]>,
}

impl Mapping {
    pub const UV: Mapping = Mapping {
        kind: MappingKind::Uv,
        axes: None,
    };
}

#[derive(Clone, PartialEq, Debug)]
pub struct ImageTexture {
    pub file: SmolStr,
    /// The components the image changes, as written (none: rayshade's
    /// choice, the surface's colours).
    pub components: Vec<Component>,
    /// What an image value of 1 and of 0 map to (`range high low`).
    pub high: f64,
    pub low: f64,
    pub smooth: bool,
    pub textsurf: Option<SurfaceId>,
    /// Repetitions along u and v; 0 repeats for ever.
    pub tile: [f64; 2],
    pub mapping: Mapping,
}

/// A texture's kind with its arguments evaluated. A surface argument is
/// `None` when its name was undefined (reported).
#[derive(Clone, PartialEq, Debug)]
pub enum TextureKind {
    Checker {
        surface: Option<SurfaceId>,
    },
    Blotch {
        blend: f64,
        surface: Option<SurfaceId>,
    },
    Bump {
        scale: f64,
    },
    Marble {
        colormap: Option<SmolStr>,
    },
    Fbm {
        offset: f64,
        scale: f64,
        h: f64,
        lambda: f64,
        octaves: i32,
        threshold: f64,
        colormap: Option<SmolStr>,
    },
    FbmBump {
        offset: f64,
        scale: f64,
        h: f64,
        lambda: f64,
        octaves: i32,
    },
    Wood,
    Gloss {
        glossiness: f64,
    },
    Cloud {
        scale: f64,
        h: f64,
        lambda: f64,
        octaves: i32,
        cthresh: f64,
        lthresh: f64,
        transcale: f64,
    },
    Sky {
        scale: f64,
        h: f64,
        lambda: f64,
        octaves: i32,
        cthresh: f64,
        lthresh: f64,
    },
    Stripe {
        surface: Option<SurfaceId>,
        width: f64,
        bump: f64,
        mapping: Mapping,
    },
    Windy {
        scale: f64,
        wind_scale: f64,
        chaos_scale: f64,
        bump_scale: f64,
        octaves: i32,
        tscale: f64,
        hscale: f64,
        offset: f64,
    },
    Mount {
        colormap: SmolStr,
        turbulence: f64,
        slope: f64,
    },
    Image(Box<ImageTexture>),
}

#[derive(Clone, PartialEq, Debug)]
pub struct Texture {
    pub kind: TextureKind,
    pub transform: Option<Box<Transform>>,
    /// The texture type keyword.
    pub keyword: Span,
    pub span: Span,
}

impl Builder {
    /// `None` for a texture the parser could not read.
    pub(crate) fn texture(
        &mut self,
        texture: &ast::Texture,
        applied: Option<SurfaceId>,
    ) -> Option<Texture> {
        let what = "texture";
        let kind = match &texture.kind {
            AstTexture::Checker(surface) => TextureKind::Checker {
                surface: self.surface(surface, applied),
            },
            AstTexture::Blotch { blend, surface } => TextureKind::Blotch {
                blend: self.number(blend, what),
                surface: self.surface(surface, applied),
            },
            AstTexture::Bump { scale } => TextureKind::Bump {
                scale: self.number(scale, what),
            },
            AstTexture::Marble { colormap } => TextureKind::Marble {
                colormap: colormap.as_ref().map(|name| name.text.clone()),
            },
            AstTexture::Fbm {
                offset,
                scale,
                h,
                lambda,
                octaves,
                threshold,
                colormap,
            } => TextureKind::Fbm {
                offset: self.number(offset, what),
                scale: self.number(scale, what),
                h: self.number(h, what),
                lambda: self.number(lambda, what),
                octaves: self.integer(octaves, what),
                threshold: self.number(threshold, what),
                colormap: colormap.as_ref().map(|name| name.text.clone()),
            },
            AstTexture::FbmBump {
                offset,
                scale,
                h,
                lambda,
                octaves,
            } => TextureKind::FbmBump {
                offset: self.number(offset, what),
                scale: self.number(scale, what),
                h: self.number(h, what),
                lambda: self.number(lambda, what),
                octaves: self.integer(octaves, what),
            },
            AstTexture::Wood => TextureKind::Wood,
            AstTexture::Gloss { glossiness } => TextureKind::Gloss {
                glossiness: self.number(glossiness, what),
            },
            AstTexture::Cloud {
                scale,
                h,
                lambda,
                octaves,
                cthresh,
                lthresh,
                transcale,
            } => TextureKind::Cloud {
                scale: self.number(scale, what),
                h: self.number(h, what),
                lambda: self.number(lambda, what),
                octaves: self.integer(octaves, what),
                cthresh: self.number(cthresh, what),
                lthresh: self.number(lthresh, what),
                transcale: self.number(transcale, what),
            },
            AstTexture::Sky {
                scale,
                h,
                lambda,
                octaves,
                cthresh,
                lthresh,
            } => TextureKind::Sky {
                scale: self.number(scale, what),
                h: self.number(h, what),
                lambda: self.number(lambda, what),
                octaves: self.integer(octaves, what),
                cthresh: self.number(cthresh, what),
                lthresh: self.number(lthresh, what),
            },
            AstTexture::Stripe {
                surface,
                width,
                bump,
                mapping,
            } => TextureKind::Stripe {
                surface: self.surface(surface, applied),
                width: self.number(width, what),
                bump: self.number(bump, what),
                mapping: mapping.as_ref().map_or(Mapping::UV, |m| self.mapping(m)),
            },
            AstTexture::Windy {
                scale,
                wind_scale,
                chaos_scale,
                bump_scale,
                octaves,
                tscale,
                hscale,
                offset,
            } => TextureKind::Windy {
                scale: self.number(scale, what),
                wind_scale: self.number(wind_scale, what),
                chaos_scale: self.number(chaos_scale, what),
                bump_scale: self.number(bump_scale, what),
                octaves: self.integer(octaves, what),
                tscale: self.number(tscale, what),
                hscale: self.number(hscale, what),
                offset: self.number(offset, what),
            },
            AstTexture::Mount {
                colormap,
                turbulence,
                slope,
            } => TextureKind::Mount {
                colormap: colormap.text.clone(),
                turbulence: self.number(turbulence, what),
                slope: self.number(slope, what),
            },
            AstTexture::Image { file, options } => {
                TextureKind::Image(Box::new(self.image(file, options, applied)))
            }
            AstTexture::Invalid => return None,
        };
        Some(Texture {
            kind,
            transform: self.transform(&texture.transforms).map(Box::new),
            keyword: texture.keyword,
            span: texture.span,
        })
    }

    fn image(
        &mut self,
        file: &ast::Name,
        options: &[ast::ImageOption],
        applied: Option<SurfaceId>,
    ) -> ImageTexture {
        let mut image = ImageTexture {
            file: file.text.clone(),
            components: Vec::new(),
            high: 1.0,
            low: 0.0,
            smooth: false,
            textsurf: None,
            tile: [0.0, 0.0],
            mapping: Mapping::UV,
        };
        for option in options {
            match &option.kind {
                ImageOptionKind::Component(component) => image.components.push(*component),
                ImageOptionKind::Range { high, low } => {
                    image.high = self.number(high, "range");
                    image.low = self.number(low, "range");
                }
                ImageOptionKind::Smooth => image.smooth = true,
                ImageOptionKind::Textsurf(surface) => {
                    image.textsurf = self.surface(surface, applied)
                }
                ImageOptionKind::Tile { u, v } => {
                    image.tile = [self.number(u, "tile"), self.number(v, "tile")]
                }
                ImageOptionKind::Map(mapping) => image.mapping = self.mapping(mapping),
            }
        }
        image
    }

    fn mapping(&mut self, mapping: &ast::Mapping) -> Mapping {
        Mapping {
            kind: mapping.kind,
            axes: mapping
                .axes
                .as_ref()
                .map(|axes| axes.each_ref().map(|axis| self.vector(axis, "map"))),
        }
    }
}
