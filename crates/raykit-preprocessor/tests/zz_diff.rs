mod common;
use std::process::Command;
const CASES: &[&str] = &[
    "#define f(x) x f\nf(1)(2)",
    "#define f(x) g(x)\n#define g(x) x\n#define h f(h)\nh",
    "#define a b\n#define b a\na b",
    "#define x 3\n#define f(a) f(x * (a))\n#undef x\n#define x 2\n#define g f\n#define z z[0]\n#define h g(~\n#define m(a) a(w)\n#define w 0,1\n#define t(a) a\n#define p() int\n#define q(x) x\n#define r(x,y) x ## y\nf(y+1) + f(f(z)) % t(t(g)(0) + t)(1);",
    "#define f(a) a*g\n#define g(a) f(a)\nf(2)(9)",
    "#define obj(x) x\n#define F obj\nF(F)(1) F (2)",
    "#define ID(x) x\nID(ID)(3) ID(ID(ID))(4)",
    "#define A B C\n#define B(x) x\n#define C (5)\nA",
    "#define L(x) x R\n#define R(y) y L\nL(1)(2)(3)(4)",
    "#define e(x) x\n#define E e(E)\nE",
    "#define AA BB\n#define BB AA\n#define f(x) x\nf(AA) f(BB)",
    "#define f(x,y) y x\nf(,) f((a,b),c) f( 1 , 2 )",
    "#define n(x) x\n#define m n(m\nm))",
    "#define f(x) (x)\n#define g f(\ng 1)",
    "#define q(x) x\nq(q)(q)(1)",
];
#[test]
fn diff() {
    for case in CASES {
        let out = Command::new("cpp").args(["-P", "-undef", "-nostdinc", "-traditional-cpp"]).arg("-").stdin(std::process::Stdio::piped()).stdout(std::process::Stdio::piped()).spawn().and_then(|mut c| { use std::io::Write; c.stdin.take().unwrap().write_all(case.as_bytes()).unwrap(); c.wait_with_output() }).unwrap();
        let _ = out;
        let out = Command::new("cpp").args(["-P", "-undef", "-nostdinc"]).arg("-").stdin(std::process::Stdio::piped()).stdout(std::process::Stdio::piped()).spawn().and_then(|mut c| { use std::io::Write; c.stdin.take().unwrap().write_all(case.as_bytes()).unwrap(); c.wait_with_output() }).unwrap();
        let gcc: String = String::from_utf8_lossy(&out.stdout).split_whitespace().collect::<Vec<_>>().join(" ");
        let run = common::run(case);
        let ours = run.text();
        let norm = |s: &str| s.chars().filter(|c| !c.is_whitespace()).collect::<String>();
        println!("{} | gcc: {gcc}\n   ours: {ours} {:?}", if norm(&gcc)==norm(&ours) {"SAME"} else {"DIFF"}, run.codes());
    }
}
