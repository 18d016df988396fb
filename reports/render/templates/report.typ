// dobsmc study report (PDF). Renders only: every value comes from the JSON
// document reports.render.pdf writes beside this file (document.json).
// Text from the document is inserted as Typst strings, never evaluated as
// markup; only the "math" fields (written by reports.render.typst_math, safe
// by construction) are evaluated, in math mode.

#let doc = json("document.json")

#set document(title: doc.title, date: none)
#set page(
  paper: "a4",
  margin: (x: 1.8cm, top: 2cm, bottom: 2cm),
  numbering: "1 / 1",
  number-align: center,
  header: context {
    if counter(page).get().first() > 1 {
      set text(size: 8pt, fill: luma(90))
      grid(columns: (1fr, auto), doc.title, doc.study)
      line(length: 100%, stroke: 0.4pt + luma(170))
    }
  },
)
#set text(size: 10pt, lang: "en")
#set par(justify: false)
#set heading(numbering: "1.1")
// spacing as block settings, not v() around the heading: a level-1 heading then sticks to what follows it
#show heading.where(level: 1): set block(above: 1.6em, below: 0.9em, sticky: true)
#set table(stroke: 0.4pt + luma(160), inset: (x: 4pt, y: 3pt))
#show table.cell.where(y: 0): set text(weight: "bold")
#show figure.caption: set text(size: 9pt)
#set figure(gap: 0.6em)

// Content no wider than the column: scaled down when it would overflow. Its width is that of `proxy`
// (by default the content itself): a table's is that of its header and its widest cell per column, so that
// a long table is not laid out once more only to be measured.
#let fit(body, proxy: none) = layout(size => {
  let w = measure(if proxy == none { body } else { proxy }).width
  if w > size.width { scale(size.width / w * 100%, reflow: true, body) } else { body }
})

#let math-of(text) = math.equation(block: false, eval(text, mode: "math"))

// verdict words in the HTML's colours: certified green, counterexample / not certified red, continuous-time only amber
#let tones = (ok: rgb("#1a7f37"), bad: rgb("#cf222e"), partial: rgb("#9a6700"))

#let cell-of(cell, best, grey: false) = {
  let body = if type(cell) == dictionary and "math" in cell { math-of(cell.math) }
    else if type(cell) == dictionary and "tone" in cell { text(fill: tones.at(cell.tone), weight: "bold", cell.text) }
    else { cell }
  if best { table.cell(fill: rgb("#dff0d8"), strong(body)) }
  else if grey { table.cell(text(fill: luma(125), body)) }
  else { table.cell(body) }
}

#let render-table(b) = {
  let ncols = b.header.len()
  let size = if b.at("size", default: "normal") == "small" or ncols > 10 { 8pt } else if ncols > 5 { 8.5pt } else { 9.5pt }
  let best = b.at("best", default: ())
  let grey = b.at("grey", default: ())  // rows not ranked: their numbers greyed
  let align-of = b.at("align", default: ())
  let columns = b.at("widths", default: none)
  // rows whose text wraps read better with every cell on the row's first line
  let valign = if b.at("valign", default: "horizon") == "top" { top } else { horizon }
  let make(rows, marks) = {
    set text(size: size)
    set par(justify: false)
    table(
      columns: if columns == none { ncols } else { columns.map(w => if w == "auto" { auto } else { eval(w) }) },
      // one alignment per column (an array, not a function: Typst then does not call it for every cell)
      align: range(ncols).map(x => (if align-of.len() > x and align-of.at(x) == "right" { right } else { left }) + valign),
      fill: (x, y) => if y == 0 { luma(235) } else if calc.even(y) { luma(249) } else { none },
      table.header(..b.header.map(h => table.cell(h))),
      ..rows.enumerate().map(((i, row)) => row.enumerate().map(((j, cell)) => {
        cell-of(cell, marks(i, j), grey: grey.len() > i and grey.at(i))
      })).flatten(),
    )
  }
  let best-at(i, j) = best.len() > i and best.at(i).len() > j and best.at(i).at(j)
  let body = make(b.rows, best-at)
  // the widest cell of each column (by its text's length), bold as a best cell is: the table's natural width
  let text-of(cell) = if type(cell) == dictionary { cell.at("text", default: cell.at("math", default: "")) } else { str(cell) }
  let widest = range(ncols).map(j => b.rows.map(r => r.at(j, default: "")).sorted(key: c => text-of(c).len()).at(-1, default: ""))
  let t = if b.rows.len() > 3 and columns == none { fit(body, proxy: make((widest,), (i, j) => true)) } else { fit(body) }
  if b.at("caption", default: "") != "" {
    figure(t, kind: table, caption: figure.caption(position: top, b.caption))
  } else { t }
}

#let render-equations(b) = {
  for row in b.rows {
    block(breakable: false, width: 100%, above: 0.9em, below: 0.9em, {
      text(weight: "bold", row.label)
      if row.at("note", default: "") != "" { text(fill: luma(80), size: 9pt, [ — #row.note]) }
      if row.at("math", default: none) != none {
        // scaled to the column; below half size it would be unreadable: the plain text instead (it wraps)
        layout(size => {
          let e = math.equation(block: true, numbering: none, eval(row.math, mode: "math"))
          let w = measure(e).width
          if w <= size.width { e }
          else if w <= 2 * size.width { scale(size.width / w * 100%, reflow: true, e) }
          else { pad(left: 1.5em, text(size: 8.5pt, font: "DejaVu Sans Mono", row.text)) }
        })
      } else if row.at("text", default: none) != none {
        pad(left: 1.5em, row.text)
      }
    })
  }
}

#let render-block(b) = {
  let kind = b.kind
  if kind == "heading" {
    heading(level: b.at("level", default: 2), b.text)
  } else if kind == "paragraph" {
    par(b.text)
  } else if kind == "note" {
    block(fill: luma(245), inset: 6pt, radius: 2pt, width: 100%, text(size: 9pt, b.text))
  } else if kind == "list" {
    list(..b.items.map(i => [#i]))
  } else if kind == "terms" {
    set text(size: 9pt)
    terms(separator: [ — ], ..b.items.map(i => terms.item(strong(i.term), i.text)))
  } else if kind == "code" {
    block(fill: luma(245), inset: 6pt, radius: 2pt, width: 100%, raw(b.text, block: true))
  } else if kind == "table" {
    render-table(b)
  } else if kind == "equations" {
    render-equations(b)
  } else if kind == "figure" {
    figure(
      image(b.file, width: b.at("width", default: 100) * 1%, alt: b.at("caption", default: none)),
      caption: b.caption,
    )
  } else if kind == "figures" {
    // a row of figures side by side (variants the paper compares)
    let n = b.items.len()
    figure(
      grid(columns: (1fr,) * n, gutter: 6pt, ..b.items.map(f => image(f.file, width: 100%))),
      caption: b.caption,
    )
  } else {
    par(repr(b))
  }
}

// ---- title and outline ----
#align(center, {
  v(0.6cm)
  text(size: 20pt, weight: "bold", doc.title)
  v(0.4em)
  text(size: 14pt, doc.study)
  v(0.8em)
  if doc.at("subtitle", default: "") != "" { text(size: 10pt, fill: luma(70), doc.subtitle) }
})
#v(0.5cm)
#if doc.at("meta", default: ()).len() > 0 {
  align(center, {
    set text(size: 9pt)
    table(columns: 2, stroke: none, align: (right, left), ..doc.meta.map(((k, v)) => (strong(k), v)).flatten())
  })
}
#v(0.4cm)
#outline(depth: 2)
#pagebreak()

// ---- the sections ----
// a landscape section (the block diagrams, wider than a portrait column at a readable size) gets its own pages
#for sec in doc.sections {
  let body = { heading(level: 1, sec.title); for b in sec.blocks { render-block(b) } }
  if sec.at("landscape", default: false) {
    page(flipped: true, margin: (x: 1.2cm, top: 2cm, bottom: 2cm), body)
  } else { body }
}
