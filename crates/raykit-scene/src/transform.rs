//! Transformations: the steps as written, and what they compose to.
//!
//! rayshade multiplies row vectors by its matrices (`p' = p M`) and
//! applies a list of transformations in the order written. glam multiplies
//! column vectors, so here a list `s1 s2 s3` composes to `M3 * M2 * M1`,
//! and the nine numbers of `transform` are the matrix's rows as rayshade
//! reads them, which are glam's columns: the first three are where the x
//! axis goes. `rotate` turns counter-clockwise (right-handed) about its
//! axis by degrees, as rayshade's `RotationMatrix` does.

use glam::{DAffine3, DMat3, DVec3};
use raykit_parser::ast;
use raykit_span::Span;

use crate::build::Builder;
use crate::eval::{AnimValue, ExprArena, TimeEnv};

#[derive(Clone, PartialEq, Debug)]
pub enum StepKind {
    Translate([AnimValue; 3]),
    Scale([AnimValue; 3]),
    /// The axis x y z, then the angle in degrees.
    Rotate([AnimValue; 4]),
    /// Nine numbers row by row, then the translation (zero when not
    /// written).
    Matrix(Box<[AnimValue; 12]>),
}

#[derive(Clone, PartialEq, Debug)]
pub struct TransformStep {
    pub kind: StepKind,
    pub span: Span,
}

impl TransformStep {
    pub fn values(&self) -> &[AnimValue] {
        match &self.kind {
            StepKind::Translate(v) | StepKind::Scale(v) => v,
            StepKind::Rotate(v) => v,
            StepKind::Matrix(v) => &v[..],
        }
    }

    fn values_mut(&mut self) -> &mut [AnimValue] {
        match &mut self.kind {
            StepKind::Translate(v) | StepKind::Scale(v) => v,
            StepKind::Rotate(v) => v,
            StepKind::Matrix(v) => &mut v[..],
        }
    }

    pub fn varies(&self) -> bool {
        self.values().iter().any(AnimValue::varies)
    }

    /// The step at the frame the scene was built for.
    pub fn matrix(&self) -> DAffine3 {
        self.matrix_with(|v| v.value)
    }

    pub fn matrix_at(&self, exprs: &ExprArena, env: &TimeEnv, stack: &mut Vec<f64>) -> DAffine3 {
        self.matrix_with(|v| v.at(exprs, env, stack))
    }

    fn matrix_with(&self, mut value: impl FnMut(&AnimValue) -> f64) -> DAffine3 {
        let mut numbers = [0.0; 12];
        for (number, v) in numbers.iter_mut().zip(self.values()) {
            *number = value(v);
        }
        let vector = |i: usize| DVec3::new(numbers[i], numbers[i + 1], numbers[i + 2]);
        match &self.kind {
            StepKind::Translate(_) => DAffine3::from_translation(vector(0)),
            StepKind::Scale(_) => DAffine3::from_scale(vector(0)),
            // rayshade warns about a zero axis and builds a matrix that is
            // no rotation; the identity is the honest stand-in.
            StepKind::Rotate(_) => match vector(0).try_normalize() {
                Some(axis) => DAffine3::from_axis_angle(axis, numbers[3].to_radians()),
                None => DAffine3::IDENTITY,
            },
            StepKind::Matrix(_) => DAffine3::from_mat3_translation(
                DMat3::from_cols(vector(0), vector(3), vector(6)),
                vector(9),
            ),
        }
    }
}

/// The transformations written after an object, texture or `eyep`.
#[derive(Clone, PartialEq, Debug)]
pub struct Transform {
    pub steps: Vec<TransformStep>,
    /// All steps composed, at the frame the scene was built for.
    pub matrix: DAffine3,
}

impl Transform {
    pub fn varies(&self) -> bool {
        self.steps.iter().any(TransformStep::varies)
    }

    /// The composed transformation at another moment (motion blur).
    pub fn matrix_at(&self, exprs: &ExprArena, env: &TimeEnv, stack: &mut Vec<f64>) -> DAffine3 {
        if !self.varies() {
            return self.matrix;
        }
        compose(
            self.steps
                .iter()
                .map(|step| step.matrix_at(exprs, env, stack)),
        )
    }

    /// Re-evaluates the time-varying steps at `env`, the build's frame.
    pub(crate) fn settle(&mut self, exprs: &ExprArena, env: &TimeEnv, stack: &mut Vec<f64>) {
        if !self.varies() {
            return;
        }
        for step in &mut self.steps {
            for value in step.values_mut() {
                value.value = value.at(exprs, env, stack);
            }
        }
        self.matrix = compose(self.steps.iter().map(TransformStep::matrix));
    }
}

/// Matrices in the order they apply.
pub fn compose(matrices: impl IntoIterator<Item = DAffine3>) -> DAffine3 {
    matrices
        .into_iter()
        .fold(DAffine3::IDENTITY, |so_far, next| next * so_far)
}

impl Builder {
    /// `None` when nothing is written, so that most objects cost nothing.
    pub(crate) fn transform(&mut self, transforms: &[ast::Transform]) -> Option<Transform> {
        if transforms.is_empty() {
            return None;
        }
        let steps: Vec<TransformStep> = transforms.iter().map(|t| self.transform_step(t)).collect();
        let matrix = compose(steps.iter().map(TransformStep::matrix));
        Some(Transform { steps, matrix })
    }

    fn transform_step(&mut self, transform: &ast::Transform) -> TransformStep {
        let vector = |builder: &mut Self, v: &ast::Vector| v.0.each_ref().map(|e| builder.anim(e));
        let kind = match &transform.kind {
            ast::TransformKind::Translate(v) => StepKind::Translate(vector(self, v)),
            ast::TransformKind::Scale(v) => StepKind::Scale(vector(self, v)),
            ast::TransformKind::Rotate { axis, angle } => {
                let [x, y, z] = vector(self, axis);
                let values = [x, y, z, self.anim(angle)];
                let fixed_zero_axis = values[..3].iter().all(|v| !v.varies() && v.value == 0.0);
                if fixed_zero_axis {
                    self.warn(
                        "degenerate-rotation-axis",
                        axis.span(),
                        "a rotation about the axis 0 0 0 turns nothing",
                        "rayshade 4.0 warns \"Degenerate rotation axis\"; raykit leaves the object unrotated",
                    );
                }
                StepKind::Rotate(values)
            }
            ast::TransformKind::Matrix { rows, translation } => {
                let mut values = [AnimValue::constant(0.0); 12];
                for (slot, expr) in values.iter_mut().zip(rows.iter()) {
                    *slot = self.anim(expr);
                }
                if let Some(translation) = translation {
                    for (slot, expr) in values[9..].iter_mut().zip(translation.0.iter()) {
                        *slot = self.anim(expr);
                    }
                }
                StepKind::Matrix(Box::new(values))
            }
        };
        TransformStep {
            kind,
            span: transform.span,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(kind: StepKind) -> TransformStep {
        TransformStep {
            kind,
            span: Span::default(),
        }
    }

    fn constants(v: [f64; 3]) -> [AnimValue; 3] {
        v.map(AnimValue::constant)
    }

    #[test]
    fn steps_apply_in_the_order_written() {
        // `scale 2 1 1 translate 0 0 -2.5`: scaled first, then moved.
        let scale = step(StepKind::Scale(constants([2.0, 1.0, 1.0])));
        let translate = step(StepKind::Translate(constants([0.0, 0.0, -2.5])));
        let m = compose([scale.matrix(), translate.matrix()]);
        assert_eq!(
            m.transform_point3(DVec3::new(1.0, 0.0, 0.0)),
            DVec3::new(2.0, 0.0, -2.5)
        );
        let reversed = compose([translate.matrix(), scale.matrix()]);
        assert_eq!(
            reversed.transform_point3(DVec3::new(1.0, 0.0, 1.0)),
            DVec3::new(2.0, 0.0, -1.5)
        );
    }

    #[test]
    fn rotation_is_counter_clockwise_in_degrees() {
        let rotate = step(StepKind::Rotate(
            [0.0, 0.0, 2.0, 90.0].map(AnimValue::constant),
        ));
        let p = rotate.matrix().transform_point3(DVec3::X);
        assert!((p - DVec3::Y).length() < 1e-12, "{p}");
    }

    #[test]
    fn matrix_rows_are_images_of_the_axes() {
        let mut values = [AnimValue::constant(0.0); 12];
        let written = [0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 5.0, 6.0, 7.0];
        for (slot, v) in values.iter_mut().zip(written) {
            *slot = AnimValue::constant(v);
        }
        let m = step(StepKind::Matrix(Box::new(values))).matrix();
        assert_eq!(m.transform_point3(DVec3::X), DVec3::new(5.0, 7.0, 7.0));
        assert_eq!(m.transform_vector3(DVec3::Y), DVec3::new(-1.0, 0.0, 0.0));
    }
}
