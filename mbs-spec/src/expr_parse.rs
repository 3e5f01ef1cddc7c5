//! The expression language of spec fields: lexer and recursive-descent parser producing an
//! unresolved syntax tree whose every node carries its byte span in the expression text.
//!
//! Grammar (`^` is right-associative and binds tighter than unary minus, as in mathematics:
//! `-x^2 = -(x^2)`, `2^3^2 = 2^9`):
//! ```text
//! expr    := term (("+" | "-") term)*
//! term    := unary (("*" | "/") unary)*
//! unary   := ("-" | "+") unary | power
//! power   := primary ("^" unary)?
//! primary := number | name | name "(" expr ("," expr)* ")" | "(" expr ")"
//! number  := digits ["." digits] [("e" | "E") ["+" | "-"] digits]  |  "." digits [exponent]
//! ```
//! Hand-written rather than a parser crate: the grammar is a dozen lines, and owning the
//! parser gives exact byte spans and our own error messages for every failure, which is the
//! point of the diagnostics.

use std::ops::Range;

use crate::expr::BinaryOp;

/// Deepest nesting of parentheses, signs and powers accepted; bounds the parser's recursion.
pub(crate) const MAX_DEPTH: usize = 64;

/// The tallest syntax tree accepted (operations on the longest path from the root to a
/// leaf). A chain `a + b + c + …` is a tree one level taller per term, and every consumer of
/// the tree (name resolution, evaluation, the derivation, the generic solver, dropping the
/// tree) walks it recursively: this limit, reported with its location, is what keeps any
/// input from overflowing their stacks. At 256 levels the spec checker runs in 1 MiB of stack
/// in a debug build (tested), half of a default 2 MiB thread, and no hand-written field
/// comes near it.
pub const MAX_HEIGHT: usize = 256;

/// A syntax node with its span in the expression text.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Ast {
    pub kind: AstKind,
    pub span: Range<usize>,
    /// Operations on the longest path to a leaf (1 for a leaf), at most [`MAX_HEIGHT`].
    pub height: usize,
}

/// The node kinds; names are not yet resolved.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum AstKind {
    Number(f64),
    Name(String),
    Neg(Box<Ast>),
    Binary(BinaryOp, Box<Ast>, Box<Ast>),
    /// A call: the function name, its span, and the arguments.
    Call(String, Range<usize>, Vec<Ast>),
}

/// A syntax error at a span of the expression text.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SyntaxError {
    pub message: String,
    pub span: Range<usize>,
    pub hint: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
enum Token {
    Number(f64),
    Name(String),
    Op(char),
    End,
}

#[derive(Debug)]
struct Lexed {
    token: Token,
    span: Range<usize>,
}

fn lex(text: &str) -> Result<Vec<Lexed>, SyntaxError> {
    let bytes = text.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        let start = i;
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_digit()
            || (c == b'.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit))
        {
            let digits = |i: &mut usize| {
                while *i < bytes.len() && bytes[*i].is_ascii_digit() {
                    *i += 1;
                }
            };
            digits(&mut i);
            if i < bytes.len() && bytes[i] == b'.' {
                i += 1;
                digits(&mut i);
            }
            if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
                let mut j = i + 1;
                if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
                    j += 1;
                }
                if j < bytes.len() && bytes[j].is_ascii_digit() {
                    i = j;
                    digits(&mut i);
                } else {
                    return Err(SyntaxError {
                        message: format!("malformed number `{}`", &text[start..j]),
                        span: start..j,
                        hint: Some("an exponent needs digits, e.g. `1e-3`".into()),
                    });
                }
            }
            if i < bytes.len()
                && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_' || bytes[i] == b'.')
            {
                let mut j = i;
                while j < bytes.len()
                    && (bytes[j].is_ascii_alphanumeric() || bytes[j] == b'_' || bytes[j] == b'.')
                {
                    j += 1;
                }
                return Err(SyntaxError {
                    message: format!("malformed number `{}`", &text[start..j]),
                    span: start..j,
                    hint: Some("write a product with `*`, e.g. `2*x`".into()),
                });
            }
            // The slice is digits, at most one '.', and a well-formed exponent: it parses.
            let value = text[start..i].parse::<f64>().map_err(|_| SyntaxError {
                message: format!("malformed number `{}`", &text[start..i]),
                span: start..i,
                hint: None,
            })?;
            tokens.push(Lexed {
                token: Token::Number(value),
                span: start..i,
            });
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            tokens.push(Lexed {
                token: Token::Name(text[start..i].to_owned()),
                span: start..i,
            });
        } else if b"+-*/^(),".contains(&c) {
            i += 1;
            tokens.push(Lexed {
                token: Token::Op(char::from(c)),
                span: start..i,
            });
        } else {
            let ch = text[start..].chars().next().unwrap_or('?');
            let end = start + ch.len_utf8();
            let hint = match ch {
                '*' | '+' => None,
                '[' | '{' => Some("only `(` and `)` group expressions".to_owned()),
                _ => Some(
                    "expressions use numbers, names, `+ - * / ^`, parentheses and function calls"
                        .to_owned(),
                ),
            };
            return Err(SyntaxError {
                message: format!("unexpected character `{ch}`"),
                span: start..end,
                hint,
            });
        }
    }
    tokens.push(Lexed {
        token: Token::End,
        span: text.len()..text.len(),
    });
    Ok(tokens)
}

struct Parser<'a> {
    text: &'a str,
    tokens: &'a [Lexed],
    position: usize,
    depth: usize,
}

/// Parse an expression text into its syntax tree.
pub(crate) fn parse(text: &str) -> Result<Ast, SyntaxError> {
    let tokens = lex(text)?;
    if tokens.len() == 1 {
        return Err(SyntaxError {
            message: "empty expression".into(),
            span: 0..text.len(),
            hint: Some("write a number or an expression such as `2*m_b`".into()),
        });
    }
    let mut parser = Parser {
        text,
        tokens: &tokens,
        position: 0,
        depth: 0,
    };
    let ast = parser.expr()?;
    match parser.peek() {
        Token::End => Ok(ast),
        Token::Op(')') => Err(parser.error_here("unmatched `)`", None)),
        _ => Err(parser.error_here(
            &format!("expected an operator, found {}", parser.describe()),
            Some("write products with `*`, e.g. `2*x`"),
        )),
    }
}

impl Parser<'_> {
    fn peek(&self) -> &Token {
        &self.tokens[self.position].token
    }

    fn span(&self) -> Range<usize> {
        self.tokens[self.position].span.clone()
    }

    fn describe(&self) -> String {
        match self.peek() {
            Token::End => "the end of the expression".into(),
            _ => format!("`{}`", &self.text[self.span()]),
        }
    }

    fn error_here(&self, message: &str, hint: Option<&str>) -> SyntaxError {
        SyntaxError {
            message: message.to_owned(),
            span: self.span(),
            hint: hint.map(str::to_owned),
        }
    }

    fn advance(&mut self) -> Range<usize> {
        let span = self.span();
        if self.position + 1 < self.tokens.len() {
            self.position += 1;
        }
        span
    }

    fn enter(&mut self) -> Result<(), SyntaxError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.error_here(
                &format!("expression nested more than {MAX_DEPTH} levels deep"),
                Some("split it into derived parameters"),
            ));
        }
        Ok(())
    }

    fn expr(&mut self) -> Result<Ast, SyntaxError> {
        self.enter()?;
        let mut left = self.term()?;
        while let Token::Op(c @ ('+' | '-')) = *self.peek() {
            self.advance();
            let right = self.term()?;
            let op = if c == '+' {
                BinaryOp::Add
            } else {
                BinaryOp::Sub
            };
            left = binary(op, left, right)?;
        }
        self.depth -= 1;
        Ok(left)
    }

    fn term(&mut self) -> Result<Ast, SyntaxError> {
        let mut left = self.unary()?;
        while let Token::Op(c @ ('*' | '/')) = *self.peek() {
            self.advance();
            let right = self.unary()?;
            let op = if c == '*' {
                BinaryOp::Mul
            } else {
                BinaryOp::Div
            };
            left = binary(op, left, right)?;
        }
        Ok(left)
    }

    fn unary(&mut self) -> Result<Ast, SyntaxError> {
        if let Token::Op(c @ ('-' | '+')) = *self.peek() {
            self.enter()?;
            let start = self.advance().start;
            let operand = self.unary()?;
            self.depth -= 1;
            let span = start..operand.span.end;
            return Ok(if c == '-' {
                let height = operand.height + 1;
                tall(&span, height)?;
                Ast {
                    kind: AstKind::Neg(Box::new(operand)),
                    span,
                    height,
                }
            } else {
                Ast {
                    kind: operand.kind,
                    span,
                    height: operand.height,
                }
            });
        }
        self.power()
    }

    fn power(&mut self) -> Result<Ast, SyntaxError> {
        let base = self.primary()?;
        if let Token::Op('^') = self.peek() {
            self.enter()?;
            self.advance();
            let exponent = self.unary()?;
            self.depth -= 1;
            return binary(BinaryOp::Pow, base, exponent);
        }
        Ok(base)
    }

    fn primary(&mut self) -> Result<Ast, SyntaxError> {
        match self.peek().clone() {
            Token::Number(v) => {
                let span = self.advance();
                Ok(Ast {
                    kind: AstKind::Number(v),
                    span,
                    height: 1,
                })
            }
            Token::Name(name) => {
                let name_span = self.advance();
                if *self.peek() != Token::Op('(') {
                    return Ok(Ast {
                        kind: AstKind::Name(name),
                        span: name_span,
                        height: 1,
                    });
                }
                self.advance();
                let mut args = vec![self.expr()?];
                while *self.peek() == Token::Op(',') {
                    self.advance();
                    args.push(self.expr()?);
                }
                if *self.peek() != Token::Op(')') {
                    return Err(self.error_here(
                        &format!(
                            "expected `,` or `)` in the call of `{name}`, found {}",
                            self.describe()
                        ),
                        None,
                    ));
                }
                let end = self.advance().end;
                let span = name_span.start..end;
                let height = args.iter().map(|a| a.height).max().unwrap_or(0) + 1;
                tall(&span, height)?;
                Ok(Ast {
                    kind: AstKind::Call(name, name_span, args),
                    span,
                    height,
                })
            }
            Token::Op('(') => {
                let start = self.advance().start;
                let inner = self.expr()?;
                if *self.peek() != Token::Op(')') {
                    return Err(self.error_here(
                        &format!("expected `)`, found {}", self.describe()),
                        Some("every `(` needs a matching `)`"),
                    ));
                }
                let end = self.advance().end;
                Ok(Ast {
                    kind: inner.kind,
                    span: start..end,
                    height: inner.height,
                })
            }
            _ => Err(self.error_here(
                &format!(
                    "expected a number, a name or `(`, found {}",
                    self.describe()
                ),
                None,
            )),
        }
    }
}

fn binary(op: BinaryOp, left: Ast, right: Ast) -> Result<Ast, SyntaxError> {
    let span = left.span.start..right.span.end;
    let height = left.height.max(right.height) + 1;
    tall(&span, height)?;
    Ok(Ast {
        kind: AstKind::Binary(op, Box::new(left), Box::new(right)),
        span,
        height,
    })
}

/// The error for a tree taller than [`MAX_HEIGHT`], at the operation that makes it so.
fn tall(span: &Range<usize>, height: usize) -> Result<(), SyntaxError> {
    if height <= MAX_HEIGHT {
        return Ok(());
    }
    // Point at the end of the span: the operator and operand that crossed the limit.
    let end = span.end;
    Err(SyntaxError {
        message: format!("expression is more than {MAX_HEIGHT} operations deep"),
        span: end.saturating_sub(1).max(span.start)..end,
        hint: Some(
            "each term of a long sum or product adds one level; split it into derived parameters"
                .into(),
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Print a tree in prefix form to compare structure.
    fn show(ast: &Ast) -> String {
        match &ast.kind {
            AstKind::Number(v) => format!("{v}"),
            AstKind::Name(n) => n.clone(),
            AstKind::Neg(a) => format!("(neg {})", show(a)),
            AstKind::Binary(op, a, b) => format!("({op} {} {})", show(a), show(b)),
            AstKind::Call(f, _, args) => {
                format!(
                    "({f} {})",
                    args.iter().map(show).collect::<Vec<_>>().join(" ")
                )
            }
        }
    }

    #[test]
    fn precedence_and_associativity() {
        let cases = [
            ("1 + 2 * 3", "(+ 1 (* 2 3))"),
            ("1 - 2 - 3", "(- (- 1 2) 3)"),
            ("8 / 4 / 2", "(/ (/ 8 4) 2)"),
            ("-x^2", "(neg (^ x 2))"),
            ("2^3^2", "(^ 2 (^ 3 2))"),
            ("2^-x", "(^ 2 (neg x))"),
            ("-2*x", "(* (neg 2) x)"),
            ("+x", "x"),
            ("(a + b) * c", "(* (+ a b) c)"),
            ("atan2(y1, x1 - 1)", "(atan2 y1 (- x1 1))"),
            ("sqrt(k_xB)", "(sqrt k_xB)"),
            ("1.5e-3 + .5 + 2E2", "(+ (+ 0.0015 0.5) 200)"),
            ("a*-b", "(* a (neg b))"),
        ];
        for (text, expected) in cases {
            assert_eq!(show(&parse(text).unwrap()), expected, "{text}");
        }
    }

    #[test]
    fn spans_cover_the_source_text() {
        let text = " 2 * sin(beta_b) ";
        let ast = parse(text).unwrap();
        assert_eq!(&text[ast.span.clone()], "2 * sin(beta_b)");
        let AstKind::Binary(_, _, call) = &ast.kind else {
            panic!("expected a product")
        };
        let AstKind::Call(_, name_span, args) = &call.kind else {
            panic!("expected a call")
        };
        assert_eq!(&text[name_span.clone()], "sin");
        assert_eq!(&text[args[0].span.clone()], "beta_b");
    }

    #[test]
    fn syntax_errors_point_at_the_problem() {
        let cases = [
            ("", "empty expression", 0..0),
            (
                "1 +",
                "expected a number, a name or `(`, found the end of the expression",
                3..3,
            ),
            (
                "(1 + 2",
                "expected `)`, found the end of the expression",
                6..6,
            ),
            ("1 + 2)", "unmatched `)`", 5..6),
            ("2 x", "expected an operator, found `x`", 2..3),
            ("2x", "malformed number `2x`", 0..2),
            ("1.2.3", "malformed number `1.2.3`", 0..5),
            ("1e", "malformed number `1e`", 0..2),
            ("a $ b", "unexpected character `$`", 2..3),
            (
                "sin(1 2)",
                "expected `,` or `)` in the call of `sin`, found `2`",
                6..7,
            ),
            ("* 3", "expected a number, a name or `(`, found `*`", 0..1),
        ];
        for (text, message, span) in cases {
            let error = parse(text).unwrap_err();
            assert_eq!(
                (error.message.as_str(), error.span),
                (message, span),
                "{text}"
            );
        }
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let text = format!("{}1{}", "(".repeat(10_000), ")".repeat(10_000));
        assert!(parse(&text).unwrap_err().message.contains("nested"));
        let text = format!("{}1", "-".repeat(10_000));
        assert!(parse(&text).unwrap_err().message.contains("nested"));
        let text = vec!["2"; 10_000].join("^");
        assert!(parse(&text).unwrap_err().message.contains("nested"));
    }

    #[test]
    fn long_chains_are_an_error_at_the_operation_that_exceeds_the_limit() {
        // 12 000 terms: a left-deep tree 12 000 levels tall, rejected while it is built.
        let text = vec!["1"; 12_000].join("+");
        let error = parse(&text).unwrap_err();
        assert!(
            error.message.contains("operations deep"),
            "{}",
            error.message
        );
        // The 257th `+` makes the tree 257 levels tall; the error points at its operand.
        let at = 2 * MAX_HEIGHT;
        assert_eq!(error.span, at..at + 1);
        let text = vec!["x"; 12_000].join("*");
        assert!(parse(&text).unwrap_err().message.contains("deep"));
        let text = format!("{}x", "sin(".repeat(300)) + &")".repeat(300);
        assert!(parse(&text).is_err());
        // At the limit exactly: accepted.
        let text = vec!["1"; MAX_HEIGHT].join("+");
        assert_eq!(parse(&text).unwrap().height, MAX_HEIGHT);
    }
}
