//! The registry: every rule raykit knows, with its stable code, name,
//! default severity and explanation. `raykit rule` prints from here, the
//! configuration is checked against it, and diagnostics carry the name.
//!
//! Some rules are found while the scene is built (`Found::Build`): the
//! builder has to resolve names and evaluate values anyway, so it reports
//! those itself, under the rule's name. The linter does not check them
//! again; it applies the configuration to the builder's findings exactly
//! as to its own, so a severity override or an allow comment works the
//! same for every rule.

use raykit_diagnostics::Severity;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Category {
    Camera,
    Names,
    Geometry,
    Lights,
    Surfaces,
    Files,
    Values,
}

impl Category {
    pub fn as_str(self) -> &'static str {
        match self {
            Category::Camera => "camera",
            Category::Names => "names",
            Category::Geometry => "geometry",
            Category::Lights => "lights",
            Category::Surfaces => "surfaces",
            Category::Files => "files",
            Category::Values => "values",
        }
    }
}

/// Which stage reports a rule's findings.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Found {
    /// The preprocessor (`include-not-found`).
    Preprocessor,
    /// The scene builder, while resolving names and evaluating values.
    Build,
    /// The linter, from the finished scene.
    Lint,
}

#[derive(Clone, Copy, Debug)]
pub struct Rule {
    /// `RK101`: stable, never reused.
    pub code: &'static str,
    /// `coincident-eye-look`: what diagnostics carry as their `code`.
    pub name: &'static str,
    pub category: Category,
    /// For rules whose finding is sometimes worse than others (a variable
    /// defined twice is an error, a surface defined twice a warning), the
    /// worst; the finding itself says which.
    pub severity: Severity,
    pub found: Found,
    /// One line, for `raykit rule --all`.
    pub summary: &'static str,
    pub explanation: &'static str,
    pub bad: &'static str,
    pub good: &'static str,
}

impl Rule {
    /// The full explanation, as `raykit rule NAME` prints it and the
    /// language server's rule links show it.
    pub fn explain(&self) -> String {
        let indent =
            |text: &str| -> String { text.lines().map(|line| format!("    {line}\n")).collect() };
        format!(
            "{} {}: {}\ncategory: {}, default severity: {}{}\n\n{}\n\nBad:\n{}\nGood:\n{}",
            self.code,
            self.name,
            self.summary,
            self.category.as_str(),
            self.severity.as_str(),
            match self.found {
                Found::Lint => "",
                Found::Build => ", found while the scene is built",
                Found::Preprocessor => ", found by the preprocessor",
            },
            self.explanation,
            indent(self.bad),
            indent(self.good),
        )
    }
}

/// Looks a rule up by name or code (`unused-surface`, `RK204`, `rk204`).
pub fn find(name_or_code: &str) -> Option<&'static Rule> {
    RULES
        .iter()
        .find(|rule| rule.name == name_or_code || rule.code.eq_ignore_ascii_case(name_or_code))
}

/// The rule a diagnostic code belongs to; `None` for findings that are not
/// rules (syntax errors, preprocessor failures), which always stand.
pub fn by_name(name: &str) -> Option<&'static Rule> {
    RULES.iter().find(|rule| rule.name == name)
}

pub(crate) fn index_of(name: &str) -> Option<usize> {
    RULES.iter().position(|rule| rule.name == name)
}

macro_rules! rules {
    ($($code:literal $name:literal $category:ident $severity:ident $found:ident
        summary: $summary:literal
        explanation: $explanation:literal
        bad: $bad:literal
        good: $good:literal)*) => {
        /// Every rule, in code order.
        pub static RULES: &[Rule] = &[$(Rule {
            code: $code,
            name: $name,
            category: Category::$category,
            severity: Severity::$severity,
            found: Found::$found,
            summary: $summary,
            explanation: $explanation,
            bad: $bad,
            good: $good,
        }),*];
    };
}

rules! {
    "RK101" "coincident-eye-look" Camera Error Lint
    summary: "`eyep` and `lookp` are the same point"
    explanation: "The viewing direction runs from the eye to the look point. When they coincide there is no direction, and rayshade cannot set up the camera."
    bad: "eyep 0 0 0\nlookp 0 0 0"
    good: "eyep 0 -8 0\nlookp 0 0 0"

    "RK102" "up-parallel-to-view" Camera Error Lint
    summary: "`up` is zero or parallel to the viewing direction"
    explanation: "The image's vertical is `up` projected onto the image plane. An `up` along the line from the eye to the look point (or a zero one) projects to nothing, so the image has no orientation."
    bad: "eyep 0 0 10\nlookp 0 0 0\nup 0 0 1"
    good: "eyep 0 0 10\nlookp 0 0 0\nup 0 1 0"

    "RK103" "fov-out-of-range" Camera Error Lint
    summary: "a field of view outside (0, 180) degrees"
    explanation: "A perspective camera sees less than a half-space: each field of view must be above 0 and below 180 degrees. rayshade computes the screen from the tangent of half the angle, which is infinite or negative outside that range."
    bad: "fov 180"
    good: "fov 60"

    "RK104" "non-square-pixels" Camera Warning Lint
    summary: "the written vfov makes pixels non-square at this `screen`"
    explanation: "Given only hfov, the Guide derives vfov as 2·atan(tan(hfov/2)·y/x), which keeps pixels square; the rayshade 4.0 program uses hfov·y/x, close to it, and raykit draws what the program draws. A written vfov far from the square-pixel value stretches the image. The finding gives that value; the fix, not applied unasked, writes it."
    bad: "screen 640 480\nfov 45 45"
    good: "screen 640 480\nfov 45"

    "RK105" "negative-aperture" Camera Error Lint
    summary: "`aperture` below 0"
    explanation: "The aperture is the diameter of the lens; 0 is a pinhole camera. A negative one has no meaning."
    bad: "aperture -0.5"
    good: "aperture 0.5"

    "RK106" "non-positive-focaldist" Camera Error Lint
    summary: "`focaldist` of 0 or less"
    explanation: "The focal distance is how far from the eye the image is sharp; it must be positive. Left out, it is the distance from `eyep` to `lookp`."
    bad: "focaldist 0"
    good: "focaldist 12"

    "RK107" "aperture-without-jitter" Camera Warning Lint
    summary: "depth of field without jittered sampling"
    explanation: "With an aperture above 0 each sample looks through a different point of the lens. The Guide advises jittered sampling for it: with one sample per pixel or `nojitter` the blur comes out as banding instead."
    bad: "aperture 0.3\nsample 1"
    good: "aperture 0.3\nsample 3"

    "RK108" "non-positive-eyesep" Camera Error Lint
    summary: "`eyesep` of 0 or less"
    explanation: "The eye separation of a stereo pair is a distance between the two eyes and must be positive."
    bad: "eyesep 0"
    good: "eyesep 0.8"

    "RK109" "eyesep-out-of-proportion" Camera Hint Lint
    summary: "`eyesep` far from a tenth of the eye-to-look distance"
    explanation: "The Guide suggests an eye separation of about a tenth of the distance from the eye to the look point. Much more gives hyperstereo (the scene looks like a small model); much less gives no depth effect. The finding gives the suggested value."
    bad: "eyep 0 -10 0\nlookp 0 0 0\neyesep 10"
    good: "eyep 0 -10 0\nlookp 0 0 0\neyesep 1"

    "RK110" "default-eye" Camera Hint Lint
    summary: "the scene leaves `eyep` at its default"
    explanation: "The rayshade 4.0 program puts the eye at (0, -10, 0) when `eyep` is left out, and so does raykit; the Guide says (0, -8, 0), so a scene that relies on the default is read differently by the two. The fix writes the program's value out, which both read alike."
    bad: "sphere 1 0 0 0"
    good: "eyep 0 -10 0\nsphere 1 0 0 0"

    "RK111" "eyep-transform-ignored" Camera Warning Build
    summary: "a transformation after `eyep`, which rayshade ignores"
    explanation: "The grammar accepts transformations after `eyep`, but rayshade 4.0 does not apply them: the eye stays at the point written. Write the transformed point instead."
    bad: "eyep 0 -8 0 translate 0 0 2"
    good: "eyep 0 -8 2"

    "RK112" "screen-too-large" Camera Warning Lint
    summary: "a `screen` with more pixels than `raykit render` draws"
    explanation: "rayshade allocates the whole image, so a huge `screen` needs gigabytes before the first ray. `raykit render` refuses images above its pixel limit (`limits.max-pixels` in raykit.toml, or `--max-pixels`); rendering at a smaller `--size` or `--width` keeps the scene's aspect."
    bad: "screen 1000000 1000000"
    good: "screen 1024 768"

    "RK201" "undefined-name" Names Error Build
    summary: "a surface, object or variable that is not defined"
    explanation: "Every name must be defined before rayshade reads its use. When a defined name of the same kind is close, the finding offers it as a fix."
    bad: "surface red diffuse 1 0 0\nsphere redd 1 0 0 0"
    good: "surface red diffuse 1 0 0\nsphere red 1 0 0 0"

    "RK202" "used-before-definition" Names Error Build
    summary: "a name used above its definition"
    explanation: "rayshade reads the file once, from the top, so a definition below a use does not count for it. Move the definition above the use."
    bad: "sphere red 1 0 0 0\nsurface red diffuse 1 0 0"
    good: "surface red diffuse 1 0 0\nsphere red 1 0 0 0"

    "RK203" "duplicate-definition" Names Error Build
    summary: "a name defined twice"
    explanation: "A variable defined twice, or a predefined name defined, is an error. A surface or named object defined again is a warning: rayshade 4.0 uses the later definition from there on, while the uses above keep the first, which is rarely what was meant."
    bad: "surface red diffuse 1 0 0\nsurface red diffuse 0.8 0 0"
    good: "surface red diffuse 1 0 0\nsurface darkred diffuse 0.8 0 0"

    "RK204" "unused-surface" Names Warning Lint
    summary: "a surface defined and never used"
    explanation: "A surface that no object, texture or other surface refers to does nothing; it is often a typo in the name at the place it was meant to be used. Surfaces defined in included files are not reported, since libraries define more than one scene uses."
    bad: "surface red diffuse 1 0 0\nsphere 1 0 0 0"
    good: "surface red diffuse 1 0 0\nsphere red 1 0 0 0"

    "RK205" "unused-object" Names Warning Lint
    summary: "a named object defined and never instantiated"
    explanation: "`name NAME object` only defines the object; it appears in the image where `object NAME` draws it. One never drawn does nothing."
    bad: "name ball sphere 1 0 0 0"
    good: "name ball sphere 1 0 0 0\nobject ball"

    "RK206" "unused-variable" Names Warning Lint
    summary: "a variable defined and never used"
    explanation: "A `define` that no expression refers to does nothing; it is often a leftover or a typo in the name where it was meant to be used."
    bad: "define r 2\nsphere 1 0 0 0"
    good: "define r 2\nsphere (r) 0 0 0"

    "RK207" "hyphen-in-name" Names Hint Lint
    summary: "a name with `-` used in an expression"
    explanation: "A name may contain `-`, so `(a-b)` is the one name `a-b`, not `a` minus `b`. Write spaces around an operator that is meant as one."
    bad: "define a-b 2\nsphere (a-b) 0 0 0"
    good: "define a 3\ndefine b 1\nsphere (a - b) 0 0 0"

    "RK208" "wrong-kind-of-name" Names Error Build
    summary: "a function used as a value, or a value called as a function"
    explanation: "Functions (`sin`, `sqrt`, ...) must be called with arguments and variables cannot be called."
    bad: "sphere (sin) 0 0 0"
    good: "sphere (sin(1)) 0 0 0"

    "RK209" "wrong-argument-count" Names Error Build
    summary: "a function called with the wrong number of arguments"
    explanation: "Each function takes a fixed number of arguments."
    bad: "sphere (sin(1, 2)) 0 0 0"
    good: "sphere (sin(1)) 0 0 0"

    "RK301" "non-positive-radius" Geometry Warning Lint
    summary: "a radius of 0 or less"
    explanation: "Spheres, discs, cylinders, cones, tori and extended lights need a positive radius; rayshade drops a degenerate object (or draws nothing). A cone may have one radius 0, but not both."
    bad: "sphere 0 0 0 0"
    good: "sphere 1 0 0 0"

    "RK302" "degenerate-triangle" Geometry Warning Lint
    summary: "a triangle whose vertices coincide or lie on a line"
    explanation: "A triangle with two equal vertices, or three on one line, has no area and no normal; rayshade drops it as degenerate."
    bad: "triangle 0 0 0  1 1 1  2 2 2"
    good: "triangle 0 0 0  1 0 0  0 1 0"

    "RK303" "degenerate-polygon" Geometry Warning Lint
    summary: "a polygon with fewer than 3 vertices, or all on a line"
    explanation: "A polygon needs at least three vertices that do not all lie on one line; otherwise it has no plane and rayshade drops it."
    bad: "polygon 0 0 0  1 0 0  2 0 0"
    good: "polygon 0 0 0  1 0 0  1 1 0"

    "RK304" "zero-length-vector" Geometry Warning Lint
    summary: "a zero normal or axis"
    explanation: "A plane's or disc's normal, a torus's up vector, and the axis of a cylinder or cone (from base to apex) give a direction; a zero one gives none and rayshade drops the object."
    bad: "plane 0 0 0  0 0 0"
    good: "plane 0 0 0  0 0 1"

    "RK305" "flat-box" Geometry Warning Lint
    summary: "a box with no extent along an axis"
    explanation: "A box whose corners are equal in x, y or z is flat; rayshade drops it as degenerate. Corners given high-first are fine: rayshade sorts them."
    bad: "box 0 0 0  1 1 0"
    good: "box 0 0 0  1 1 1"

    "RK306" "torus-tube-too-thick" Geometry Warning Lint
    summary: "a torus whose tube radius is not below its swept radius"
    explanation: "When the tube is as thick as the ring is wide, the torus closes over its centre and its surface intersects itself; rayshade's quartic solver then gives holes and artifacts."
    bad: "torus 1 1  0 0 0  0 0 1"
    good: "torus 2 0.5  0 0 0  0 0 1"

    "RK307" "degenerate-blob" Geometry Warning Lint
    summary: "a blob with no elements or a threshold of 0 or less"
    explanation: "A blob is the surface where the summed field of its elements equals the threshold. Without elements there is no field; with a threshold of 0 or less the surface is everywhere or nowhere."
    bad: "blob 0  1 1 0 0 0"
    good: "blob 0.5  1 1 0 0 0"

    "RK308" "zero-grid-voxels" Geometry Error Lint
    summary: "a grid with 0 voxels along an axis"
    explanation: "`grid x y z` divides its bounding box into x by y by z voxels; each count must be at least 1, or rayshade divides by zero."
    bad: "grid 0 4 4 sphere 1 0 0 0 end"
    good: "grid 4 4 4 sphere 1 0 0 0 end"

    "RK309" "singular-transform" Geometry Warning Lint
    summary: "`scale` by 0 or a `transform` matrix that cannot be inverted"
    explanation: "rayshade inverts every transformation to carry rays into the object's space. A scale factor of 0 or a matrix whose determinant is 0 flattens the object and cannot be inverted."
    bad: "sphere 1 0 0 0 scale 1 0 1"
    good: "sphere 1 0 0 0 scale 1 0.01 1"

    "RK310" "empty-aggregate" Geometry Warning Build
    summary: "a list, grid or CSG object with nothing in it"
    explanation: "rayshade 4.0 warns \"Null object defined\" and drops an aggregate without objects."
    bad: "list end"
    good: "list sphere 1 0 0 0 end"

    "RK311" "csg-operand-count" Geometry Warning Build
    summary: "a CSG object without exactly two operands"
    explanation: "`union`, `intersect` and `difference` combine exactly two objects; rayshade 4.0 warns and drops any other."
    bad: "union sphere 1 0 0 0 end"
    good: "union sphere 1 0 0 0 sphere 1 1 0 0 end"

    "RK312" "open-csg-operand" Geometry Warning Lint
    summary: "a CSG operand that is not a closed solid"
    explanation: "CSG decides inside from outside, so the Guide requires closed objects. Planes, discs, triangles, polygons and heightfields are surfaces, and rayshade's cylinders and cones are open tubes without end caps: as operands they give wrong results."
    bad: "difference box -1 -1 -1 1 1 1 cylinder 0.5 0 0 -2 0 0 2 end"
    good: "difference box -1 -1 -1 1 1 1 sphere 1.2 0 0 0 end"

    "RK313" "cone-is-cylinder" Geometry Hint Lint
    summary: "a cone whose radii are equal"
    explanation: "rayshade makes a cylinder of a cone with equal radii; writing `cylinder` says so."
    bad: "cone 1 0 0 0  1 0 0 2"
    good: "cylinder 1 0 0 0  0 0 2"

    "RK314" "degenerate-rotation-axis" Geometry Warning Build
    summary: "`rotate` about a zero axis"
    explanation: "A rotation needs an axis; rayshade cannot rotate about a zero vector."
    bad: "sphere 1 0 0 0 rotate 0 0 0 45"
    good: "sphere 1 0 0 0 rotate 0 0 1 45"

    "RK315" "nesting-too-deep" Geometry Error Build
    summary: "objects nested deeper than raykit supports"
    explanation: "raykit leaves out objects nested more than 10,000 deep, so that no tool recurses without bound."
    bad: "list list list ... end end end"
    good: "list sphere 1 0 0 0 end"

    "RK401" "no-light" Lights Warning Lint
    summary: "a scene with objects and no light source"
    explanation: "Without a light source rayshade adds one directional light; ambient light alone shows objects flat. A scene meant to be lit this way says so with a `light` line."
    bad: "sphere 1 0 0 0"
    good: "light 1 point 0 -10 10\nsphere 1 0 0 0"

    "RK402" "negative-intensity" Lights Warning Lint
    summary: "a light with a negative intensity"
    explanation: "A negative intensity takes light away, which is not physical and usually a sign slip."
    bad: "light -1 point 0 0 10"
    good: "light 1 point 0 0 10"

    "RK403" "spot-angles-reversed" Lights Warning Lint
    summary: "a spot light whose inner angle is above its outer angle"
    explanation: "A spot light's fall-off begins at the inner angle and reaches zero at the outer one; the inner must not be the larger."
    bad: "light 1 spot 0 0 10  0 0 0  1  30 20"
    good: "light 1 spot 0 0 10  0 0 0  1  20 30"

    "RK404" "area-light-samples" Lights Error Lint
    summary: "an area light with fewer than 1 sample along an edge"
    explanation: "An area light is sampled at u by v points; each count must be at least 1."
    bad: "light 1 area 0 0 5  1 0 5 0  0 1 5 4"
    good: "light 1 area 0 0 5  1 0 5 4  0 1 5 4"

    "RK405" "non-positive-index" Surfaces Error Lint
    summary: "an index of refraction of 0 or less"
    explanation: "Snell's law divides by the index of refraction; it must be positive (1 is vacuum, about 1.5 glass)."
    bad: "surface glass transp 1 index 0"
    good: "surface glass transp 1 index 1.5"

    "RK406" "transp-without-index" Surfaces Hint Lint
    summary: "a transparent surface without an index of refraction"
    explanation: "Without `index` a transparent surface has index 1 and bends no light: it looks like a tinted film rather than glass or water."
    bad: "surface glass transp 0.9"
    good: "surface glass transp 0.9 index 1.5"

    "RK407" "negative-color" Surfaces Warning Lint
    summary: "a colour with a negative component"
    explanation: "Colour components are amounts of red, green and blue light, from 0 up; a negative one subtracts light and gives odd colours."
    bad: "surface s diffuse -0.2 0.5 0.5"
    good: "surface s diffuse 0.2 0.5 0.5"

    "RK408" "invalid-index" Surfaces Error Build
    summary: "an atmosphere index of refraction of 0 or less"
    explanation: "The atmosphere's index of refraction, like a surface's, must be positive."
    bad: "atmosphere 0 fog 1 1 1 0.1 0.1 0.1"
    good: "atmosphere 1 fog 1 1 1 0.1 0.1 0.1"

    "RK501" "include-not-found" Files Error Preprocessor
    summary: "an `#include` file that does not exist"
    explanation: "The preprocessor looks for the file next to the including file, then in each include directory (`-I`, `[preprocessor] include-dirs`). The finding shows where it looked."
    bad: "#include \"missing.ray\""
    good: "#include \"surfaces.ray\""

    "RK502" "file-not-found" Files Error Lint
    summary: "a heightfield, image texture or colormap file that does not exist"
    explanation: "rayshade reads these files when it renders. raykit looks for them next to the scene file, then in the include directories, and shows the path it resolved."
    bad: "heightfield missing.hf"
    good: "heightfield terrain.hf"

    "RK503" "outfile-ignored" Files Info Lint
    summary: "`outfile` in a scene"
    explanation: "`raykit render` writes the image where its own `-o` says, not where the scene's `outfile` does; rayshade itself honours it."
    bad: "outfile picture.rle"
    good: "/* raykit render -o picture.png */"

    "RK601" "varies-with-time" Values Error Build
    summary: "a time-varying value where a constant is needed"
    explanation: "Only transformation arguments and `define`s used by them may change with `time` or `frame`; everything else is read once."
    bad: "sphere (time) 0 0 0"
    good: "sphere 1 0 0 0 translate (time) 0 0"

    "RK602" "division-by-zero" Values Error Build
    summary: "`%` by a number below 1"
    explanation: "rayshade's `%` works on integers; a divisor that truncates to 0 divides by zero."
    bad: "define x (5 % 0.5)"
    good: "define x (5 % 2)"

    "RK603" "integer-out-of-range" Values Error Build
    summary: "an integer argument outside what rayshade stores"
    explanation: "Counts and sizes (`screen`, `sample`, `grid`, ...) are C integers; a larger value wraps around in rayshade."
    bad: "screen 1e12 512"
    good: "screen 1024 512"

    "RK604" "not-a-finite-number" Values Warning Build
    summary: "a value that is infinite or not a number"
    explanation: "A value that overflows, or a function outside its domain (`sqrt(-1)`), gives infinity or NaN, which poisons everything computed from it."
    bad: "sphere (sqrt(-1)) 0 0 0"
    good: "sphere (sqrt(1)) 0 0 0"

    "RK605" "repeated-setting" Values Warning Build
    summary: "a setting written more than once"
    explanation: "Only the last of the same setting counts; the earlier ones are dead and usually a leftover."
    bad: "screen 512 512\nscreen 640 480"
    good: "screen 640 480"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_and_names_are_unique_and_well_formed() {
        for (i, rule) in RULES.iter().enumerate() {
            assert!(
                rule.code.starts_with("RK") && rule.code.len() == 5,
                "{}",
                rule.code
            );
            assert!(
                rule.name
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c == '-'),
                "{}",
                rule.name
            );
            for other in &RULES[i + 1..] {
                assert_ne!(rule.code, other.code);
                assert_ne!(rule.name, other.name);
            }
        }
        assert!(RULES.windows(2).all(|w| w[0].code < w[1].code));
    }

    #[test]
    fn found_by_name_or_code() {
        assert_eq!(find("unused-surface").unwrap().code, "RK204");
        assert_eq!(find("rk204").unwrap().name, "unused-surface");
        assert!(find("no-such-rule").is_none());
    }
}
