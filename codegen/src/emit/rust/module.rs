//! The items of a generated module: the parameter struct, the model type,
//! its inherent impl and (when every trait method is emitted) its
//! `eomgen_runtime::Dynamics` impl.

use std::collections::BTreeSet;

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use super::docs::{doc_line, doc_lines};
use super::function::{ModuleCx, TEXT_MARKER};
use super::printer::{float_tokens, ident};
use super::{FunctionStats, allowed_lints};
use crate::emit::EmitError;
use crate::ident::camel_ident;
use crate::model::{Model, ParamRef, Parameter};
use crate::outputs::{Arg, Body, Function, OutputFn, Outputs, Shape, quaternion_offsets};

/// The emitted methods, sorted into the two impl blocks.
#[derive(Default)]
pub(super) struct Methods {
    pub(super) trait_fns: TokenStream,
    pub(super) inherent_fns: TokenStream,
    /// Methods of the `eomgen_runtime::DynamicsDerivatives` impl.
    pub(super) derivative_fns: TokenStream,
    /// Per program function, in emission order.
    pub(super) stats: Vec<FunctionStats>,
}

/// Every function of `functions`, in table order; trait methods go into the
/// trait impl when `with_trait` (`DynamicsDerivatives` methods when
/// `with_derivatives`), else they are inherent `pub fn`s.
pub(super) fn methods(
    cx: &ModuleCx<'_>,
    outputs: &Outputs<'_>,
    functions: &BTreeSet<Function>,
    (with_trait, with_derivatives): (bool, bool),
) -> Result<Methods, EmitError> {
    let mut m = Methods::default();
    for &function in functions {
        if function.is_derivative() && cx.d.derivatives.is_none() {
            return Err(EmitError::NotDerived { function: function.name().to_string() });
        }
        let f = outputs.get(function);
        let in_derivatives_block = function.in_derivatives_trait() && with_derivatives;
        let in_trait_block = (f.in_trait && with_trait) || in_derivatives_block;
        let (tokens, helpers) = match &f.body {
            Body::Exprs(exprs) => {
                let e = cx.function(&f, exprs, &outputs.compiled(function), !in_trait_block)?;
                outputs.release(function);
                m.stats.push(e.stats);
                (e.tokens, e.helpers)
            }
            Body::Delegate(target) => (delegate(&cx.d.model, &f, *target, !in_trait_block), TokenStream::new()),
            Body::ReactionsAfterForward => (reactions_after_forward(&cx.d.model, &f, with_trait), TokenStream::new()),
        };
        if in_derivatives_block {
            m.derivative_fns.extend(tokens)
        } else if in_trait_block {
            m.trait_fns.extend(tokens)
        } else {
            m.inherent_fns.extend(tokens)
        }
        // A function's helper parts follow it.
        m.inherent_fns.extend(helpers);
    }
    Ok(m)
}

/// `name: &[f64; N]` for every argument of `f`.
fn signature(model: &Model, args: &[Arg]) -> Vec<TokenStream> {
    args.iter()
        .map(|a| {
            let (name, len) = (ident(a.name()), Literal::usize_unsuffixed(a.len(model)));
            quote!(#name: &[f64; #len])
        })
        .collect()
}

fn return_type(shape: &Shape) -> TokenStream {
    match *shape {
        Shape::Scalar => quote!(f64),
        Shape::Vector(n) => {
            let n = Literal::usize_unsuffixed(n);
            quote!([f64; #n])
        }
        Shape::Matrix(rows, cols) => {
            let (rows, cols) = (Literal::usize_unsuffixed(rows), Literal::usize_unsuffixed(cols));
            quote!([[f64; #cols]; #rows])
        }
        Shape::Matrices(ref blocks) => {
            let types = blocks.iter().map(|&(r, c)| return_type(&Shape::Matrix(r, c)));
            quote!((#(#types),*))
        }
    }
}

/// `fn name(&self, q, v, u) -> .. { self.target(q, v, u) }`.
fn delegate(model: &Model, f: &OutputFn, target: Function, public: bool) -> TokenStream {
    let (doc, name, target) = (doc_lines(f.doc), ident(f.name), ident(target.name()));
    let (sig, ret) = (signature(model, f.args), return_type(&f.shape));
    let call_args = f.args.iter().map(|a| ident(a.name()));
    let vis = if public { quote!(pub) } else { TokenStream::new() };
    quote! {
        #doc
        #[inline]
        #vis fn #name(&self, #(#sig),*) -> #ret {
            self.#target(#(#call_args),*)
        }
    }
}

/// `joint_reactions(q, v, u)`: the reactions at the accelerations of forward
/// dynamics (through the trait when the module implements it).
fn reactions_after_forward(model: &Model, f: &OutputFn, with_trait: bool) -> TokenStream {
    let (doc, name, at) = (doc_lines(f.doc), ident(f.name), ident(Function::JointReactionsAt.name()));
    let (sig, ret) = (signature(model, f.args), return_type(&f.shape));
    let forward = if with_trait {
        quote!(eomgen_runtime::Dynamics::forward_dynamics(self, q, v, u))
    } else {
        quote!(self.forward_dynamics(q, v, u))
    };
    quote! {
        #doc
        #[inline]
        pub fn #name(&self, #(#sig),*) -> #ret {
            let vdot = #forward;
            self.#at(q, v, u, &vdot)
        }
    }
}

/// The parameter struct and its `Default` (the model file's values).
pub(super) fn params_item(cx: &ModuleCx<'_>) -> Result<TokenStream, EmitError> {
    let d = cx.d;
    let m = &d.model;
    let params_ty = ident(&format!("{}Params", camel_ident(&m.name)));
    let mut fields = TokenStream::new();
    let mut defaults = TokenStream::new();
    for (p, f) in d.params.iter().zip(&cx.param_fields) {
        let doc = doc_line(&format!("`{}` ({}); model file value {}.", p.path, param_unit(m, p), crate::text::number(p.value)));
        let v = float_tokens(p.value, "parameters")?;
        fields.extend(quote! { #doc pub #f: f64, });
        defaults.extend(quote! { #f: #v, });
    }
    let params_doc =
        doc_line(&format!("Symbolic parameters of `{}`; `Default` holds the model file's values.", m.name));
    if d.params.iter().all(|p| p.value == 0.0) {
        return Ok(quote! {
            #params_doc
            #[derive(Debug, Clone, Copy, PartialEq, Default)]
            pub struct #params_ty { #fields }
        });
    }
    let allow = allowed_lints();
    Ok(quote! {
        #params_doc
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #params_ty { #fields }

        #allow
        impl Default for #params_ty {
            fn default() -> Self {
                Self { #defaults }
            }
        }
    })
}

/// The model type and its inherent impl holding `inherent_fns`.
pub(super) fn type_items(model: &Model, inherent_fns: &TokenStream) -> TokenStream {
    let camel = camel_ident(&model.name);
    let (ty, params_ty) = (ident(&camel), ident(&format!("{camel}Params")));
    let [nq, nv, nu] = [model.nq(), model.nv(), model.nu()].map(Literal::usize_unsuffixed);
    let name = &model.name;
    let type_doc = doc_line(&if model.description.is_empty() {
        format!("Model `{name}`, generated by eomgen.")
    } else {
        format!("{} (model `{name}`, generated by eomgen).", crate::text::lines(&model.description).join(" "))
    });
    let allow = allowed_lints();
    quote! {
        #type_doc
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct #ty {
            /// Values of the symbolic parameters (`Default`: the model file's).
            pub params: #params_ty,
        }

        #allow
        impl #ty {
            /// Number of position coordinates.
            pub const NQ: usize = #nq;
            /// Number of velocity coordinates.
            pub const NV: usize = #nv;
            /// Number of inputs.
            pub const NU: usize = #nu;

            /// The model with the parameter values of the model file.
            pub fn new() -> Self {
                Self::default()
            }

            /// The model with other parameter values.
            pub fn with_params(params: #params_ty) -> Self {
                Self { params }
            }

            #inherent_fns
        }
    }
}

/// `impl eomgen_runtime::Dynamics<NQ, NV, NU>` holding `trait_fns`.
pub(super) fn trait_impl(model: &Model, trait_fns: &TokenStream) -> TokenStream {
    let camel = camel_ident(&model.name);
    let (ty, params_ty) = (ident(&camel), ident(&format!("{camel}Params")));
    let [nq, nv, nu] = [model.nq(), model.nv(), model.nu()].map(Literal::usize_unsuffixed);
    let name = &model.name;
    let (q_names, v_names, u_names) =
        (str_array(&model.q_names()), str_array(&model.v_names()), str_array(&model.u_names()));
    let quats = quaternion_offsets(model).into_iter().map(Literal::usize_unsuffixed);
    let allow = allowed_lints();
    quote! {
        #allow
        impl eomgen_runtime::Dynamics<#nq, #nv, #nu> for #ty {
            type Params = #params_ty;
            const NAME: &'static str = #name;
            const Q_NAMES: [&'static str; #nq] = #q_names;
            const V_NAMES: [&'static str; #nv] = #v_names;
            const U_NAMES: [&'static str; #nu] = #u_names;
            const QUATERNIONS: &'static [usize] = &[#(#quats),*];

            fn params(&self) -> &Self::Params {
                &self.params
            }

            fn params_mut(&mut self) -> &mut Self::Params {
                &mut self.params
            }

            #trait_fns
        }
    }
}

/// `impl eomgen_runtime::DynamicsDerivatives<NQ, NV, NU>` holding `derivative_fns`.
pub(super) fn derivatives_impl(model: &Model, derivative_fns: &TokenStream) -> TokenStream {
    let ty = ident(&camel_ident(&model.name));
    let [nq, nv, nu] = [model.nq(), model.nv(), model.nu()].map(Literal::usize_unsuffixed);
    let allow = allowed_lints();
    quote! {
        #allow
        impl eomgen_runtime::DynamicsDerivatives<#nq, #nv, #nu> for #ty {
            #derivative_fns
        }
    }
}

/// Unit of a parameter, for the doc comment of its field.
fn param_unit(model: &Model, p: &Parameter) -> &'static str {
    let spring = |j: usize, k: usize| model.joints.get(j).map_or("", |j| j.kind.model().spring_units()[k]);
    match p.target {
        ParamRef::Mass(_) => "kg",
        ParamRef::Com(..) | ParamRef::ParentPoint(..) | ParamRef::ChildPoint(..) => "m",
        ParamRef::Inertia(..) => "kg m^2",
        ParamRef::Stiffness(j) => spring(j, 0),
        ParamRef::Damping(j) => spring(j, 1),
        ParamRef::Rest(j) => spring(j, 2),
        ParamRef::Gravity(_) => "m/s^2",
        ParamRef::GravityMu => "m^3/s^2",
        ParamRef::J2Coefficient => "1",
        ParamRef::J2Radius => "m",
    }
}

/// A string array literal.
fn str_array(names: &[String]) -> TokenStream {
    quote!([#(#names),*])
}

/// A blank line between consecutive items (prettyplease packs them): after
/// a closing brace that ends an item, before the next item's docs,
/// attributes or keyword. Function bodies are straight-line, so a `}` alone on
/// a line always ends an item, a struct or an impl. A marker item
/// ([`TEXT_MARKER`]) stands for a method: it starts and ends an item.
pub(super) fn space_items(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 20);
    let mut lines = text.lines().peekable();
    let is_marker = |l: &str| l.trim_start().starts_with(TEXT_MARKER);
    while let Some(line) = lines.next() {
        out.push_str(line);
        out.push('\n');
        let closes = line.trim() == "}" || is_marker(line);
        let next_starts_item = lines.peek().is_some_and(|n| {
            let n = n.trim_start();
            ["///", "#[", "pub ", "fn ", "impl", "const ", "type ", TEXT_MARKER].iter().any(|k| n.starts_with(k))
        });
        let field_ends = line.trim_end().ends_with(',') || line.trim_end().ends_with(';');
        if (closes || (field_ends && is_item_line(line))) && next_starts_item {
            out.push('\n');
        }
    }
    out
}

/// `const X: .. = ..;` / `type P = ..;` at item level (not a `let`).
fn is_item_line(line: &str) -> bool {
    let t = line.trim_start();
    t.starts_with("const ") || t.starts_with("pub const ") || t.starts_with("type ")
}
