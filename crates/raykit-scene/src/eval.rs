//! Expressions as rayshade 4.0 evaluates them.
//!
//! A parenthesised expression is compiled (without recursion, so a deeply
//! nested one cannot overflow the stack) into a short postfix program of
//! [`Op`]s and run on a value stack. Where rayshade needs a constant, the
//! program runs once and is dropped; an animated value (a transform
//! argument or a `define`) that varies with time keeps its program in the
//! scene's [`ExprArena`], so a renderer can evaluate it again at any ray
//! time for motion blur. Programs refer to time-varying variables by
//! [`VarId`] rather than inlining them, so chains of `define`s stay linear
//! in size; a [`TimeEnv`] holds every variable's value at one moment.
//!
//! Semantics follow rayshade's own code where the documentation is silent:
//! the predefined constants are truncated ([`PI`], [`DTOR`], [`RTOD`]),
//! `%` truncates both operands to integers first ([`modulo`]), and
//! `linear` compares as `LinearTime` does ([`linear`]).

use raykit_diagnostics::Diagnostic;
use raykit_parser::ast::{self, BinaryOp, ExprKind, SmolStr, UnaryOp};
use raykit_span::Span;

use crate::names;

/// rayshade's `pi`, truncated as in its symbol table: `(pi)` is 3.141592.
#[allow(clippy::approx_constant)] // the truncation is the point
pub const PI: f64 = 3.141592;
/// rayshade's `dtor`, truncated: `(dtor * 180)` is 3.14154, not pi.
pub const DTOR: f64 = 0.017453;
/// rayshade's `rtod`, truncated.
pub const RTOD: f64 = 57.29578;

/// rayshade's tolerance for "equal" floats (`EPSILON` in its sources).
pub(crate) const EPSILON: f64 = 1e-5;

/// Names an expression can use without defining them.
pub const PREDEFINED_VARIABLES: [&str; 5] = ["pi", "dtor", "rtod", "time", "frame"];

/// A `define`d variable: an index into [`crate::Scene::variables`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct VarId(pub u32);

/// `define NAME value`.
#[derive(Clone, PartialEq, Debug)]
pub struct Variable {
    pub name: SmolStr,
    /// The name where it is defined.
    pub span: Span,
    /// The whole `define` item.
    pub item: Span,
    pub value: AnimValue,
}

/// The builtin functions. Only `linear` varies with time (it reads `time`).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Function {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sqrt,
    Hypot,
    Linear,
}

impl Function {
    pub const ALL: [Function; 9] = [
        Function::Sin,
        Function::Cos,
        Function::Tan,
        Function::Asin,
        Function::Acos,
        Function::Atan,
        Function::Sqrt,
        Function::Hypot,
        Function::Linear,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Function::Sin => "sin",
            Function::Cos => "cos",
            Function::Tan => "tan",
            Function::Asin => "asin",
            Function::Acos => "acos",
            Function::Atan => "atan",
            Function::Sqrt => "sqrt",
            Function::Hypot => "hypot",
            Function::Linear => "linear",
        }
    }

    pub fn from_name(name: &str) -> Option<Function> {
        Function::ALL.into_iter().find(|f| f.name() == name)
    }

    pub fn arity(self) -> usize {
        match self {
            Function::Hypot => 2,
            Function::Linear => 4,
            _ => 1,
        }
    }

    fn apply(self, args: &[f64], time: f64) -> f64 {
        let arg = |i: usize| args.get(i).copied().unwrap_or(f64::NAN);
        match self {
            Function::Sin => arg(0).sin(),
            Function::Cos => arg(0).cos(),
            Function::Tan => arg(0).tan(),
            Function::Asin => arg(0).asin(),
            Function::Acos => arg(0).acos(),
            Function::Atan => arg(0).atan(),
            Function::Sqrt => arg(0).sqrt(),
            Function::Hypot => arg(0).hypot(arg(1)),
            Function::Linear => linear(time, arg(0), arg(1), arg(2), arg(3)),
        }
    }
}

/// `linear(t0, v0, t1, v1)` at `time`, in the order of rayshade's
/// `LinearTime`: v0 before t0, v1 after t1, v0 when t0 and t1 are equal,
/// the straight line between otherwise.
pub fn linear(time: f64, t0: f64, v0: f64, t1: f64, v1: f64) -> f64 {
    if time < t0 {
        v0
    } else if time > t1 {
        v1
    } else if (t1 - t0).abs() < EPSILON {
        v0
    } else {
        v0 + (v1 - v0) * (time - t0) / (t1 - t0)
    }
}

/// Something an expression cannot compute.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Fault {
    /// The right side of `%` truncates to zero; rayshade 4.0 dies of a
    /// floating-point exception there.
    ModuloByZero,
}

/// rayshade's `%`: `(int)a % (int)b`. Both sides are truncated toward
/// zero first, so `(7.5 % 2)` is 1 (fmod would give 1.5); the sign follows
/// the left side, as in C.
pub fn modulo(a: f64, b: f64) -> Result<f64, Fault> {
    let divisor = b.trunc();
    if divisor == 0.0 {
        return Err(Fault::ModuloByZero);
    }
    Ok(a.trunc() % divisor)
}

fn binary(op: BinaryOp, a: f64, b: f64) -> Result<f64, Fault> {
    Ok(match op {
        BinaryOp::Add => a + b,
        BinaryOp::Sub => a - b,
        BinaryOp::Mul => a * b,
        BinaryOp::Div => a / b,
        BinaryOp::Mod => modulo(a, b)?,
        BinaryOp::Pow => a.powf(b),
    })
}

/// One step of a compiled expression, in postfix order.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Op {
    Number(f64),
    Time,
    Frame,
    /// A time-varying `define`; constant ones are inlined as numbers.
    Variable(VarId),
    Negate,
    Binary(BinaryOp),
    Call(Function),
}

/// The moment at which animated values are evaluated: the time, the frame
/// number, and the value of every variable then.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeEnv {
    pub time: f64,
    pub frame: f64,
    variables: Vec<f64>,
}

impl TimeEnv {
    pub(crate) fn new(time: f64, frame: f64, variables: Vec<f64>) -> Self {
        TimeEnv {
            time,
            frame,
            variables,
        }
    }

    /// For expressions known not to vary: they read neither the time nor
    /// any variable.
    pub(crate) fn timeless() -> Self {
        TimeEnv::new(0.0, 0.0, Vec::new())
    }

    pub fn variable(&self, id: VarId) -> f64 {
        self.variables
            .get(id.0 as usize)
            .copied()
            .unwrap_or(f64::NAN)
    }

    /// Adds the value of the next variable; each may use the ones before.
    pub(crate) fn push_variable(&mut self, value: f64) {
        self.variables.push(value);
    }
}

/// Runs a program; `stack` is scratch space, reused to avoid allocating.
pub fn run(ops: &[Op], env: &TimeEnv, stack: &mut Vec<f64>) -> Result<f64, Fault> {
    stack.clear();
    for op in ops {
        let value = match *op {
            Op::Number(v) => v,
            Op::Time => env.time,
            Op::Frame => env.frame,
            Op::Variable(id) => env.variable(id),
            Op::Negate => -stack.pop().unwrap_or(f64::NAN),
            Op::Binary(op) => {
                let b = stack.pop().unwrap_or(f64::NAN);
                let a = stack.pop().unwrap_or(f64::NAN);
                binary(op, a, b)?
            }
            Op::Call(function) => {
                let first = stack.len().saturating_sub(function.arity());
                let value = function.apply(&stack[first..], env.time);
                stack.truncate(first);
                value
            }
        };
        stack.push(value);
    }
    Ok(stack.pop().unwrap_or(f64::NAN))
}

/// A time-varying expression kept in the scene's [`ExprArena`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct AnimExprId(pub u32);

/// The programs of every time-varying value of a scene, end to end.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExprArena {
    ops: Vec<Op>,
    programs: Vec<(u32, u32)>,
}

impl ExprArena {
    pub(crate) fn add(&mut self, program: &[Op]) -> AnimExprId {
        let start = self.ops.len() as u32;
        self.ops.extend_from_slice(program);
        self.programs.push((start, self.ops.len() as u32));
        AnimExprId(self.programs.len() as u32 - 1)
    }

    pub fn program(&self, id: AnimExprId) -> &[Op] {
        let (start, end) = self.programs[id.0 as usize];
        &self.ops[start as usize..end as usize]
    }

    pub fn len(&self) -> usize {
        self.programs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.programs.is_empty()
    }

    /// The value at `env`; a fault (`%` by zero) gives NaN, as the build
    /// has reported it where it could.
    pub fn eval(&self, id: AnimExprId, env: &TimeEnv, stack: &mut Vec<f64>) -> f64 {
        run(self.program(id), env, stack).unwrap_or(f64::NAN)
    }
}

/// A transform argument or `define` value: its value at the frame the
/// scene was built for, and, when it varies with time, the program that
/// computes it at any other moment.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct AnimValue {
    pub value: f64,
    pub expr: Option<AnimExprId>,
}

impl AnimValue {
    pub fn constant(value: f64) -> Self {
        AnimValue { value, expr: None }
    }

    pub fn varies(&self) -> bool {
        self.expr.is_some()
    }

    pub fn at(&self, exprs: &ExprArena, env: &TimeEnv, stack: &mut Vec<f64>) -> f64 {
        match self.expr {
            Some(id) => exprs.eval(id, env, stack),
            None => self.value,
        }
    }
}

/// The value of a plain signed number, without compiling anything: most
/// numbers in large scenes are these.
#[inline]
pub(crate) fn literal(expr: &ast::Expr) -> Option<f64> {
    match &expr.kind {
        ExprKind::Number(v) => Some(*v),
        ExprKind::Unary(op, inner) => match inner.kind {
            ExprKind::Number(v) => Some(if *op == UnaryOp::Neg { -v } else { v }),
            _ => None,
        },
        _ => None,
    }
}

/// What a name inside an expression stands for.
pub(crate) enum Lookup {
    Number(f64),
    Varying(VarId),
    /// Not a variable; the scope has recorded the reference and will
    /// report it.
    Missing,
}

/// The variables an expression can see, and where to report problems.
pub(crate) trait Resolve {
    /// Looks up and records a use of a variable defined with `define`.
    fn variable(&mut self, name: &ast::Name) -> Lookup;
    /// Whether `name` is a defined variable (for "not a function").
    fn is_variable(&self, name: &str) -> bool;
    fn report(&mut self, diagnostic: Diagnostic);
}

pub(crate) struct Compiled {
    /// False when the expression could not be compiled (a diagnostic has
    /// been reported, or the parser already reported an invalid part).
    pub ok: bool,
    /// The first name that makes the expression vary with time.
    pub varies_because_of: Option<Span>,
}

impl Compiled {
    fn varies_with(&mut self, cause: Span) {
        self.varies_because_of.get_or_insert(cause);
    }
}

/// Resolves names against a finished scene's variables: the last
/// definition of each name, as an editor sees the file.
pub(crate) struct SceneVariables<'a> {
    pub variables: &'a [Variable],
}

impl Resolve for SceneVariables<'_> {
    fn variable(&mut self, name: &ast::Name) -> Lookup {
        match self.variables.iter().rposition(|v| *v.name == *name.text) {
            Some(i) if self.variables[i].value.varies() => Lookup::Varying(VarId(i as u32)),
            Some(i) => Lookup::Number(self.variables[i].value.value),
            None => Lookup::Missing,
        }
    }

    fn is_variable(&self, name: &str) -> bool {
        self.variables.iter().any(|v| &*v.name == name)
    }

    fn report(&mut self, _diagnostic: Diagnostic) {}
}

/// Compiles `expr` into `out` (cleared first), resolving names in `scope`.
pub(crate) fn compile(expr: &ast::Expr, scope: &mut impl Resolve, out: &mut Vec<Op>) -> Compiled {
    enum Task<'e> {
        Visit(&'e ast::Expr),
        Emit(Op),
    }
    out.clear();
    let mut compiled = Compiled {
        ok: true,
        varies_because_of: None,
    };
    let mut tasks = vec![Task::Visit(expr)];
    while let Some(task) = tasks.pop() {
        let expr = match task {
            Task::Emit(op) => {
                out.push(op);
                continue;
            }
            Task::Visit(expr) => expr,
        };
        match &expr.kind {
            ExprKind::Number(v) => out.push(Op::Number(*v)),
            ExprKind::Var(name) => match name.text.as_ref() {
                "pi" => out.push(Op::Number(PI)),
                "dtor" => out.push(Op::Number(DTOR)),
                "rtod" => out.push(Op::Number(RTOD)),
                "time" => {
                    compiled.varies_with(name.span);
                    out.push(Op::Time);
                }
                "frame" => {
                    compiled.varies_with(name.span);
                    out.push(Op::Frame);
                }
                text if Function::from_name(text).is_some() => {
                    scope.report(
                        Diagnostic::error(
                            "wrong-kind-of-name",
                            name.span,
                            format!("`{text}` is a function, not a number"),
                        )
                        .with_note(format!("call it: `{text}(...)`")),
                    );
                    compiled.ok = false;
                }
                _ => match scope.variable(name) {
                    Lookup::Number(v) => out.push(Op::Number(v)),
                    Lookup::Varying(id) => {
                        compiled.varies_with(name.span);
                        out.push(Op::Variable(id));
                    }
                    Lookup::Missing => compiled.ok = false,
                },
            },
            ExprKind::Unary(op, inner) => {
                if *op == UnaryOp::Neg {
                    tasks.push(Task::Emit(Op::Negate));
                }
                tasks.push(Task::Visit(inner));
            }
            ExprKind::Binary(op, operands) => {
                tasks.push(Task::Emit(Op::Binary(*op)));
                tasks.push(Task::Visit(&operands[1]));
                tasks.push(Task::Visit(&operands[0]));
            }
            ExprKind::Call(call) => {
                match check_call(call, scope) {
                    Some(function) => {
                        if function == Function::Linear {
                            compiled.varies_with(call.function.span);
                        }
                        tasks.push(Task::Emit(Op::Call(function)));
                    }
                    // The arguments are still visited so that the names in
                    // them count as used.
                    None => compiled.ok = false,
                }
                tasks.extend(call.args.iter().rev().map(Task::Visit));
            }
            ExprKind::Paren(inner) => tasks.push(Task::Visit(inner)),
            ExprKind::Invalid => compiled.ok = false,
        }
    }
    compiled
}

fn check_call(call: &ast::Call, scope: &mut impl Resolve) -> Option<Function> {
    let name = &call.function;
    let Some(function) = Function::from_name(&name.text) else {
        let diagnostic =
            if scope.is_variable(&name.text) || PREDEFINED_VARIABLES.contains(&&*name.text) {
                Diagnostic::error(
                    "wrong-kind-of-name",
                    name.span,
                    format!("`{}` is a number, not a function", name.text),
                )
            } else {
                let suggestion = raykit_diagnostics::closest_match(
                    &name.text,
                    Function::ALL.iter().map(|f| f.name()),
                );
                names::undefined_name("function", name, suggestion)
            };
        scope.report(diagnostic);
        return None;
    };
    if call.args.len() != function.arity() {
        let plural = if function.arity() == 1 { "" } else { "s" };
        scope.report(
            Diagnostic::error(
                "wrong-argument-count",
                name.span,
                format!(
                    "`{}` takes {} argument{plural}, not {}",
                    function.name(),
                    function.arity(),
                    call.args.len()
                ),
            )
            .with_note("rayshade 4.0 does not check and computes garbage"),
        );
        return None;
    }
    Some(function)
}

/// A number as C's `printf("%f")` writes it, which is what `print` shows.
pub fn format_like_printf(value: f64) -> String {
    if value.is_nan() {
        "nan".to_owned()
    } else if value.is_infinite() {
        if value > 0.0 { "inf" } else { "-inf" }.to_owned()
    } else {
        format!("{value:.6}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_ast::*;
    use std::collections::HashMap;

    #[derive(Default)]
    struct Vars {
        values: HashMap<&'static str, Lookup>,
        reported: Vec<Diagnostic>,
    }

    impl Resolve for Vars {
        fn variable(&mut self, name: &ast::Name) -> Lookup {
            match self.values.get(&*name.text) {
                Some(Lookup::Number(v)) => Lookup::Number(*v),
                Some(Lookup::Varying(id)) => Lookup::Varying(*id),
                _ => Lookup::Missing,
            }
        }
        fn is_variable(&self, name: &str) -> bool {
            self.values.contains_key(name)
        }
        fn report(&mut self, diagnostic: Diagnostic) {
            self.reported.push(diagnostic);
        }
    }

    fn eval_in(expr: &ast::Expr, vars: &mut Vars, env: &TimeEnv) -> (Compiled, Option<f64>) {
        let mut ops = Vec::new();
        let compiled = compile(expr, vars, &mut ops);
        let value = compiled
            .ok
            .then(|| run(&ops, env, &mut Vec::new()).unwrap_or(f64::NAN));
        (compiled, value)
    }

    fn eval(expr: &ast::Expr) -> f64 {
        eval_in(expr, &mut Vars::default(), &TimeEnv::timeless())
            .1
            .unwrap()
    }

    #[test]
    fn operators() {
        assert_eq!(eval(&bin(BinaryOp::Add, num(1.0), num(2.0))), 3.0);
        assert_eq!(eval(&bin(BinaryOp::Sub, num(1.0), num(2.0))), -1.0);
        assert_eq!(eval(&bin(BinaryOp::Mul, num(3.0), num(2.0))), 6.0);
        assert_eq!(eval(&bin(BinaryOp::Div, num(3.0), num(2.0))), 1.5);
        assert_eq!(eval(&bin(BinaryOp::Pow, num(2.0), num(10.0))), 1024.0);
        assert_eq!(eval(&bin(BinaryOp::Pow, num(4.5), num(0.5))), 4.5f64.sqrt());
        assert_eq!(eval(&neg(bin(BinaryOp::Pow, num(2.0), num(2.0)))), -4.0);
        assert!(eval(&bin(BinaryOp::Div, num(1.0), num(0.0))).is_infinite());
    }

    #[test]
    fn modulo_truncates_like_rayshade() {
        assert_eq!(eval(&bin(BinaryOp::Mod, num(7.0), num(3.0))), 1.0);
        assert_eq!(eval(&bin(BinaryOp::Mod, num(7.5), num(2.0))), 1.0);
        assert_eq!(eval(&bin(BinaryOp::Mod, num(-7.0), num(3.0))), -1.0);
        assert_eq!(eval(&bin(BinaryOp::Mod, num(7.0), num(3.9))), 1.0);
        assert_eq!(modulo(5.0, 0.5), Err(Fault::ModuloByZero));
    }

    #[test]
    fn truncated_constants() {
        assert_eq!(eval(&var("pi")).to_string(), "3.141592");
        assert_eq!(
            format_like_printf(eval(&bin(BinaryOp::Mul, var("dtor"), num(180.0)))),
            "3.141540"
        );
        assert_eq!(eval(&var("rtod")), 57.29578);
        assert_eq!(
            format_like_printf(eval(&call(
                "sin",
                vec![bin(BinaryOp::Div, var("pi"), num(2.0))]
            ))),
            "1.000000"
        );
    }

    #[test]
    fn functions() {
        assert_eq!(eval(&call("sqrt", vec![num(16.0)])), 4.0);
        assert_eq!(eval(&call("hypot", vec![num(3.0), num(4.0)])), 5.0);
        assert_eq!(eval(&call("atan", vec![num(1.0)])), 1f64.atan());
        assert_eq!(eval(&call("acos", vec![num(1.0)])), 0.0);
        assert!(eval(&call("asin", vec![num(2.0)])).is_nan());
    }

    #[test]
    fn linear_holds_outside_its_interval() {
        assert_eq!(linear(-1.0, 0.0, 2.0, 30.0, -2.0), 2.0);
        assert_eq!(linear(15.0, 0.0, 2.0, 30.0, -2.0), 0.0);
        assert_eq!(linear(31.0, 0.0, 2.0, 30.0, -2.0), -2.0);
        assert_eq!(linear(5.0, 5.0, 1.0, 5.0, 9.0), 1.0);
    }

    #[test]
    fn wrong_arity_is_an_error() {
        let mut vars = Vars::default();
        let (compiled, _) = eval_in(
            &call("hypot", vec![num(3.0)]),
            &mut vars,
            &TimeEnv::timeless(),
        );
        assert!(!compiled.ok);
        assert_eq!(vars.reported[0].code, "wrong-argument-count");
        assert_eq!(vars.reported[0].message, "`hypot` takes 2 arguments, not 1");
    }

    #[test]
    fn unknown_function_suggests_a_builtin() {
        let mut vars = Vars::default();
        let (compiled, _) = eval_in(
            &call("sinn", vec![num(3.0)]),
            &mut vars,
            &TimeEnv::timeless(),
        );
        assert!(!compiled.ok);
        assert_eq!(vars.reported[0].code, "undefined-name");
        assert_eq!(vars.reported[0].message, "no function named `sinn`");
        assert_eq!(vars.reported[0].fixes[0].edits[0].replacement, "sin");
    }

    #[test]
    fn names_of_the_wrong_kind() {
        let mut vars = Vars::default();
        vars.values.insert("x", Lookup::Number(2.0));
        let (compiled, _) = eval_in(&call("x", vec![num(3.0)]), &mut vars, &TimeEnv::timeless());
        assert!(!compiled.ok);
        assert_eq!(vars.reported[0].message, "`x` is a number, not a function");
        let (compiled, _) = eval_in(&var("sqrt"), &mut vars, &TimeEnv::timeless());
        assert!(!compiled.ok);
        assert_eq!(vars.reported[1].code, "wrong-kind-of-name");
    }

    #[test]
    fn time_varying_detection() {
        let mut vars = Vars::default();
        vars.values.insert("constant", Lookup::Number(2.0));
        vars.values.insert("moving", Lookup::Varying(VarId(0)));
        let env = TimeEnv::new(3.0, 7.0, vec![10.0]);
        let cases = [
            (
                bin(BinaryOp::Mul, var("constant"), var("pi")),
                false,
                2.0 * PI,
            ),
            (bin(BinaryOp::Mul, var("time"), num(2.0)), true, 6.0),
            (bin(BinaryOp::Add, var("frame"), num(1.0)), true, 8.0),
            (
                call("linear", vec![num(0.0), num(0.0), num(6.0), num(12.0)]),
                true,
                6.0,
            ),
            (
                bin(BinaryOp::Sub, var("moving"), var("constant")),
                true,
                8.0,
            ),
            (call("sin", vec![num(0.0)]), false, 0.0),
        ];
        for (expr, varying, value) in cases {
            let (compiled, result) = eval_in(&expr, &mut vars, &env);
            assert_eq!(compiled.varies_because_of.is_some(), varying, "{expr:?}");
            assert_eq!(result, Some(value), "{expr:?}");
        }
    }

    #[test]
    fn deep_nesting_does_not_overflow() {
        let mut expr = num(1.0);
        for _ in 0..200_000 {
            expr = paren(neg(expr));
        }
        assert_eq!(eval(&expr), 1.0);
        // The tree is as deep as the loop; drop it without recursion.
        let mut pending = vec![expr];
        while let Some(mut e) = pending.pop() {
            if let ExprKind::Paren(inner) | ExprKind::Unary(_, inner) = &mut e.kind {
                pending.push(std::mem::replace(&mut **inner, num(0.0)));
            }
        }
    }

    #[test]
    fn arena_re_evaluates_at_any_time() {
        let mut vars = Vars::default();
        let mut ops = Vec::new();
        let expr = call("linear", vec![num(0.0), num(0.0), num(30.0), num(1440.0)]);
        assert!(compile(&expr, &mut vars, &mut ops).ok);
        let mut arena = ExprArena::default();
        let id = arena.add(&ops);
        let value = AnimValue {
            value: 0.0,
            expr: Some(id),
        };
        let mut stack = Vec::new();
        assert_eq!(
            value.at(&arena, &TimeEnv::new(15.0, 16.0, vec![]), &mut stack),
            720.0
        );
        assert_eq!(
            value.at(&arena, &TimeEnv::new(-1.0, 0.0, vec![]), &mut stack),
            0.0
        );
        assert_eq!(
            AnimValue::constant(4.0).at(&arena, &TimeEnv::timeless(), &mut stack),
            4.0
        );
    }

    #[test]
    fn printf_format() {
        assert_eq!(format_like_printf(5.0), "5.000000");
        assert_eq!(format_like_printf(f64::INFINITY), "inf");
        assert_eq!(format_like_printf(f64::NAN), "nan");
    }
}
