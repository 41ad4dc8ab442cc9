//! Line breaking of the generated statements: the Oppen pretty-printing
//! algorithm exactly as `prettyplease` 0.3 runs it (its `algorithm.rs`,
//! itself adapted from rustc's `rustc_ast_pretty/src/pp.rs`; MIT OR
//! Apache-2.0), with its margin (89 columns), indent (4) and minimum
//! space (60). `prettyplease` does not export its printer, and the
//! statements and method signatures it would print are fed here as the same
//! begin / break / string / end tokens ([`super::code`], [`super::item`]), so the text is the same bytes
//! that the `quote` -> `syn` -> `prettyplease` pipeline printed, without
//! building and parsing a syntax tree per `let`.

use std::collections::VecDeque;

/// Right margin of `prettyplease`.
const MARGIN: isize = 89;
/// Space a broken line keeps however deep it is indented.
const MIN_SPACE: isize = 60;
/// Indentation step.
pub(super) const INDENT: isize = 4;
/// Size of a token that never fits (a hard break).
const SIZE_INFINITY: isize = 0xffff;

#[derive(Clone, Copy, PartialEq)]
enum Breaks {
    Consistent,
    Inconsistent,
}

#[derive(Clone, Copy, Default)]
struct BreakToken {
    offset: isize,
    blank_space: usize,
    pre_break: Option<char>,
    never_break: bool,
}

#[derive(Clone, Copy)]
struct BeginToken {
    offset: isize,
    breaks: Breaks,
}

#[derive(Clone, Copy)]
enum Token<'a> {
    String(&'a str),
    Break(BreakToken),
    Begin(BeginToken),
    End,
}

#[derive(Clone, Copy)]
enum PrintFrame {
    Fits,
    Broken(usize, Breaks),
}

#[derive(Clone, Copy)]
struct BufEntry<'a> {
    token: Token<'a>,
    size: isize,
}

/// The printer: tokens in, text out (`prettyplease::algorithm::Printer`).
pub(super) struct Layout<'a> {
    out: String,
    /// Columns left on the current line.
    space: isize,
    /// Tokens not yet printed and their sizes; `offset` is the abstract index of `buf[0]`.
    buf: VecDeque<BufEntry<'a>>,
    offset: usize,
    left_total: isize,
    right_total: isize,
    /// Abstract indices of open begins and pending breaks.
    scan_stack: VecDeque<usize>,
    print_stack: Vec<PrintFrame>,
    indent: usize,
    pending_indentation: usize,
}

impl<'a> Layout<'a> {
    /// A printer whose lines start at column `indent`, inside an already
    /// broken block (a function body), as `prettyplease` is at a statement.
    pub(super) fn new(indent: usize, out: String) -> Layout<'a> {
        Layout {
            out,
            space: Layout::line_space(indent) as isize,
            buf: VecDeque::new(),
            offset: 0,
            left_total: 0,
            right_total: 0,
            scan_stack: VecDeque::new(),
            print_stack: vec![PrintFrame::Broken(indent, Breaks::Consistent)],
            indent,
            pending_indentation: indent,
        }
    }

    /// Columns a line indented by `indent` has for its text.
    pub(super) fn line_space(indent: usize) -> usize {
        (MARGIN - indent as isize).max(MIN_SPACE) as usize
    }

    /// The text, after flushing what is buffered.
    pub(super) fn finish(mut self) -> String {
        self.flush();
        self.out
    }

    /// Prints what is buffered.
    pub(super) fn flush(&mut self) {
        if !self.scan_stack.is_empty() {
            self.check_stack(0);
            self.advance_left();
        }
    }

    /// The text so far, to append to directly between two [`Layout::restart`]s.
    pub(super) fn text_mut(&mut self) -> &mut String {
        &mut self.out
    }

    /// The state of [`Layout::new`] at column `indent`, keeping the text
    /// and the buffers' memory: one printer lays out a body's statements.
    pub(super) fn restart(&mut self, indent: usize) {
        self.space = Layout::line_space(indent) as isize;
        self.buf.clear();
        self.offset = 0;
        self.left_total = 0;
        self.right_total = 0;
        self.scan_stack.clear();
        self.print_stack.clear();
        self.print_stack.push(PrintFrame::Broken(indent, Breaks::Consistent));
        self.indent = indent;
        self.pending_indentation = indent;
    }

    /// An inconsistent box: its breaks break one by one, as needed.
    pub(super) fn ibox(&mut self, offset: isize) {
        self.scan_begin(BeginToken { offset, breaks: Breaks::Inconsistent });
    }

    /// A consistent box: all of its breaks break when it does not fit.
    pub(super) fn cbox(&mut self, offset: isize) {
        self.scan_begin(BeginToken { offset, breaks: Breaks::Consistent });
    }

    pub(super) fn end(&mut self) {
        self.scan_end();
    }

    pub(super) fn word(&mut self, s: &'a str) {
        self.scan_string(s);
    }

    /// A break printed as `blank_space` spaces when it fits.
    fn spaces(&mut self, blank_space: usize) {
        self.scan_break(BreakToken { blank_space, ..BreakToken::default() });
    }

    pub(super) fn zerobreak(&mut self) {
        self.spaces(0);
    }

    pub(super) fn space(&mut self) {
        self.spaces(1);
    }

    pub(super) fn nbsp(&mut self) {
        self.word(" ");
    }

    pub(super) fn hardbreak(&mut self) {
        self.spaces(SIZE_INFINITY as usize);
    }

    pub(super) fn neverbreak(&mut self) {
        self.scan_break(BreakToken { never_break: true, ..BreakToken::default() });
    }

    /// The break after the last element of a list: a `,` when it breaks.
    pub(super) fn trailing_comma(&mut self) {
        self.scan_break(BreakToken { pre_break: Some(','), ..BreakToken::default() });
    }

    /// Shifts the last break (or nothing, after a begin).
    pub(super) fn shift(&mut self, offset: isize) {
        if let Some(BufEntry { token: Token::Break(b), .. }) = self.buf.back_mut() {
            b.offset += offset;
        }
    }

    fn push(&mut self, entry: BufEntry<'a>) -> usize {
        self.buf.push_back(entry);
        self.offset + self.buf.len() - 1
    }

    fn at(&mut self, index: usize) -> &mut BufEntry<'a> {
        let i = index - self.offset;
        &mut self.buf[i]
    }

    fn pop_first(&mut self) -> Option<BufEntry<'a>> {
        let e = self.buf.pop_front()?;
        self.offset += 1;
        Some(e)
    }

    fn reset_if_idle(&mut self) {
        if self.scan_stack.is_empty() {
            self.left_total = 1;
            self.right_total = 1;
            self.offset += self.buf.len();
            self.buf.clear();
        }
    }

    fn scan_begin(&mut self, token: BeginToken) {
        self.reset_if_idle();
        let right = self.push(BufEntry { token: Token::Begin(token), size: -self.right_total });
        self.scan_stack.push_back(right);
    }

    fn scan_end(&mut self) {
        if self.scan_stack.is_empty() {
            self.print_end();
            return;
        }
        if let Some(&BufEntry { token: Token::Break(b), .. }) = self.buf.back() {
            let n = self.buf.len();
            if n >= 2 && matches!(self.buf[n - 2].token, Token::Begin(_)) {
                // An empty box: drop it and its break.
                self.buf.pop_back();
                self.buf.pop_back();
                self.scan_stack.pop_back();
                self.scan_stack.pop_back();
                self.right_total -= b.blank_space as isize;
                return;
            }
        }
        let right = self.push(BufEntry { token: Token::End, size: -1 });
        self.scan_stack.push_back(right);
    }

    fn scan_break(&mut self, token: BreakToken) {
        if self.scan_stack.is_empty() {
            self.reset_if_idle();
        } else {
            self.check_stack(0);
        }
        let right = self.push(BufEntry { token: Token::Break(token), size: -self.right_total });
        self.scan_stack.push_back(right);
        self.right_total += token.blank_space as isize;
    }

    fn scan_string(&mut self, s: &'a str) {
        if self.scan_stack.is_empty() {
            self.print_string(s);
        } else {
            let len = s.len() as isize;
            self.push(BufEntry { token: Token::String(s), size: len });
            self.right_total += len;
            self.check_stream();
        }
    }

    fn check_stream(&mut self) {
        while self.right_total - self.left_total > self.space {
            if self.scan_stack.front() == Some(&self.offset) {
                self.scan_stack.pop_front();
                if let Some(first) = self.buf.front_mut() {
                    first.size = SIZE_INFINITY;
                }
            }
            self.advance_left();
            if self.buf.is_empty() {
                break;
            }
        }
    }

    fn advance_left(&mut self) {
        while self.buf.front().is_some_and(|e| e.size >= 0) {
            let Some(left) = self.pop_first() else { break };
            match left.token {
                Token::String(s) => {
                    self.left_total += left.size;
                    self.print_string(s);
                }
                Token::Break(b) => {
                    self.left_total += b.blank_space as isize;
                    self.print_break(b, left.size);
                }
                Token::Begin(b) => self.print_begin(b, left.size),
                Token::End => self.print_end(),
            }
        }
    }

    fn check_stack(&mut self, mut depth: usize) {
        while let Some(&index) = self.scan_stack.back() {
            let right_total = self.right_total;
            let entry = self.at(index);
            match entry.token {
                Token::Begin(_) => {
                    if depth == 0 {
                        break;
                    }
                    entry.size += right_total;
                    self.scan_stack.pop_back();
                    depth -= 1;
                }
                Token::End => {
                    entry.size = 1;
                    self.scan_stack.pop_back();
                    depth += 1;
                }
                Token::Break(_) => {
                    entry.size += right_total;
                    self.scan_stack.pop_back();
                    if depth == 0 {
                        break;
                    }
                }
                Token::String(_) => break,
            }
        }
    }

    fn print_begin(&mut self, token: BeginToken, size: isize) {
        if size > self.space {
            self.print_stack.push(PrintFrame::Broken(self.indent, token.breaks));
            self.indent = (self.indent as isize + token.offset).max(0) as usize;
        } else {
            self.print_stack.push(PrintFrame::Fits);
        }
    }

    fn print_end(&mut self) {
        if let Some(PrintFrame::Broken(indent, _)) = self.print_stack.pop() {
            self.indent = indent;
        }
    }

    fn print_break(&mut self, token: BreakToken, size: isize) {
        let fits = token.never_break
            || match self.print_stack.last() {
                Some(PrintFrame::Fits) => true,
                Some(PrintFrame::Broken(_, Breaks::Consistent)) => false,
                Some(PrintFrame::Broken(_, Breaks::Inconsistent)) | None => size <= self.space,
            };
        if fits {
            self.pending_indentation += token.blank_space;
            self.space -= token.blank_space as isize;
        } else {
            if let Some(pre_break) = token.pre_break {
                self.print_indent();
                self.out.push(pre_break);
            }
            self.out.push('\n');
            let indent = self.indent as isize + token.offset;
            self.pending_indentation = indent.max(0) as usize;
            self.space = (MARGIN - indent).max(MIN_SPACE);
        }
    }

    fn print_string(&mut self, s: &str) {
        self.print_indent();
        self.out.push_str(s);
        self.space -= s.len() as isize;
    }

    fn print_indent(&mut self) {
        push_spaces(&mut self.out, self.pending_indentation);
        self.pending_indentation = 0;
    }
}

/// Appends `n` spaces.
pub(super) fn push_spaces(out: &mut String, mut n: usize) {
    const SPACES: &str = "                                                                ";
    while n > 0 {
        let k = n.min(SPACES.len());
        out.push_str(&SPACES[..k]);
        n -= k;
    }
}
