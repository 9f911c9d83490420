// IDL lexer and recursive-descent parser that fills a TypeRegistry.
//
// Names are resolved while parsing (IDL requires declaration before use). Because the
// registry ignores #include and treats all files as one specification, a file that uses a
// type from a file not yet parsed is retried after the others; only when no file makes
// progress is the first such error reported.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <limits>
#include <optional>

#include "pivot/idl_codec/registry.h"
#include "pivot_idl_text/idl_text.h"

namespace pivot::idl_codec {

struct TypeRegistry::Storage {
  std::vector<std::unique_ptr<Type>> types;
  std::map<TypeKind, const Type*> primitives;
};

IdlError::IdlError(SourceLocation location, const std::string& problem)
    : std::runtime_error(location.ToString() + ": " + problem),
      location_(std::move(location)),
      problem_(problem) {}

namespace {

// Raised for a name that is not (yet) declared; the registry may retry the file later.
class UnresolvedName : public IdlError {
 public:
  using IdlError::IdlError;
};

enum class Tok { kIdent, kInt, kFloat, kString, kChar, kPunct, kEnd };

struct Token {
  Tok kind = Tok::kEnd;
  std::string text;
  uint64_t int_value = 0;
  int line = 0;
  int column = 0;
};

std::string Describe(const Token& t) {
  switch (t.kind) {
    case Tok::kEnd: return "end of file";
    case Tok::kString: return "string literal";
    case Tok::kChar: return "character literal";
    default: return "'" + t.text + "'";
  }
}

class Lexer {
 public:
  Lexer(const std::string& file, std::string_view text) : file_(file), text_(text) {}

  std::vector<Token> Run() {
    std::vector<Token> out;
    while (true) {
      SkipSpaceAndComments();
      Token t;
      t.line = line_;
      t.column = column_;
      if (pos_ >= text_.size()) {
        t.kind = Tok::kEnd;
        out.push_back(t);
        return out;
      }
      const char c = text_[pos_];
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        t.kind = Tok::kIdent;
        while (pos_ < text_.size() &&
               (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_')) {
          t.text += Advance();
        }
      } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                 (c == '.' && pos_ + 1 < text_.size() &&
                  std::isdigit(static_cast<unsigned char>(text_[pos_ + 1])))) {
        LexNumber(&t);
      } else if (c == '"') {
        t.kind = Tok::kString;
        t.text = LexQuoted('"', t);
      } else if (c == '\'') {
        t.kind = Tok::kChar;
        t.text = LexQuoted('\'', t);
      } else {
        t.kind = Tok::kPunct;
        static const char* const kTwo[] = {"::", "<<", ">>"};
        bool two = false;
        for (const char* p : kTwo) {
          if (text_.compare(pos_, 2, p) == 0) {
            t.text = p;
            Advance();
            Advance();
            two = true;
            break;
          }
        }
        if (!two) {
          static const std::string kOne = "{}[]()<>;,:=@+-*/%|&^~";
          if (kOne.find(c) == std::string::npos) {
            throw IdlError(Here(), std::string("unexpected character '") + c + "'");
          }
          t.text = std::string(1, Advance());
        }
      }
      out.push_back(std::move(t));
    }
  }

 private:
  SourceLocation Here() const { return {file_, line_, column_}; }

  char Advance() {
    const char c = text_[pos_++];
    if (c == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    return c;
  }

  void SkipSpaceAndComments() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        Advance();
        at_line_start_ = true;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        Advance();
      } else if (text_.compare(pos_, 2, "//") == 0) {
        while (pos_ < text_.size() && text_[pos_] != '\n') Advance();
      } else if (text_.compare(pos_, 2, "/*") == 0) {
        const SourceLocation start = Here();
        Advance();
        Advance();
        while (pos_ < text_.size() && text_.compare(pos_, 2, "*/") != 0) Advance();
        if (pos_ >= text_.size()) throw IdlError(start, "unterminated /* comment");
        Advance();
        Advance();
      } else if (c == '#' && at_line_start_) {
        // Preprocessor directive: all files share one scope, so #include is not needed.
        while (pos_ < text_.size() && text_[pos_] != '\n') {
          if (text_[pos_] == '\\' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') Advance();
          Advance();
        }
      } else {
        at_line_start_ = false;
        return;
      }
    }
  }

  void LexNumber(Token* t) {
    const size_t start = pos_;
    bool is_float = false;
    if (text_.compare(pos_, 2, "0x") == 0 || text_.compare(pos_, 2, "0X") == 0) {
      Advance();
      Advance();
      while (pos_ < text_.size() && std::isxdigit(static_cast<unsigned char>(text_[pos_]))) {
        Advance();
      }
    } else {
      while (pos_ < text_.size()) {
        const char c = text_[pos_];
        if (std::isdigit(static_cast<unsigned char>(c))) {
          Advance();
        } else if (c == '.' || c == 'e' || c == 'E') {
          is_float = true;
          Advance();
          if ((c == 'e' || c == 'E') && pos_ < text_.size() &&
              (text_[pos_] == '+' || text_[pos_] == '-')) {
            Advance();
          }
        } else {
          break;
        }
      }
      if (pos_ < text_.size() && (text_[pos_] == 'd' || text_[pos_] == 'D')) {
        is_float = true;  // fixed-point literal suffix; kept as text
        Advance();
      }
    }
    t->text = std::string(text_.substr(start, pos_ - start));
    if (pos_ < text_.size() &&
        (std::isalpha(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_')) {
      throw IdlError({file_, t->line, t->column},
                     "malformed number '" + t->text + text_[pos_] + "'");
    }
    if (is_float) {
      t->kind = Tok::kFloat;
      return;
    }
    t->kind = Tok::kInt;
    errno = 0;
    int base = 10;
    if (t->text.size() > 1 && t->text[0] == '0') {
      base = (t->text[1] == 'x' || t->text[1] == 'X') ? 16 : 8;
    }
    char* end = nullptr;
    t->int_value = std::strtoull(t->text.c_str(), &end, base);
    if (errno == ERANGE || end == nullptr || *end != '\0' || t->text == "0x" || t->text == "0X") {
      throw IdlError({file_, t->line, t->column}, "bad integer literal '" + t->text + "'");
    }
  }

  std::string LexQuoted(char quote, const Token& t) {
    std::string s;
    Advance();
    while (true) {
      if (pos_ >= text_.size() || text_[pos_] == '\n') {
        throw IdlError({file_, t.line, t.column}, "unterminated literal");
      }
      const char c = Advance();
      if (c == quote) break;
      s += c;
      if (c == '\\' && pos_ < text_.size()) s += Advance();
    }
    return s;
  }

  std::string file_;
  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
  bool at_line_start_ = true;
};

struct Annotations {
  bool key = false;
};

}  // namespace

// Parses one file into the registry. On any error the registry is left as before the file
// (the caller rolls back by the recorded marks).
class Parser {
 public:
  Parser(TypeRegistry* registry, const IdlSource& source)
      : reg_(registry), file_(source.name), tokens_(Lexer(source.name, source.text).Run()) {}

  void Run() {
    while (Peek().kind != Tok::kEnd) Definition();
  }

  // Names added by this parser, so a failed file can be rolled back.
  std::vector<std::string> added_types;
  std::vector<std::string> added_constants;

 private:
  // ---- token helpers ------------------------------------------------------------------
  const Token& Peek(size_t ahead = 0) const {
    const size_t i = std::min(pos_ + ahead, tokens_.size() - 1);
    return tokens_[i];
  }
  const Token& Next() {
    const Token& t = tokens_[pos_];
    if (pos_ + 1 < tokens_.size()) ++pos_;
    return t;
  }
  SourceLocation Loc(const Token& t) const { return {file_, t.line, t.column}; }
  bool IsPunct(const char* p, size_t ahead = 0) const {
    const Token& t = Peek(ahead);
    return t.kind == Tok::kPunct && t.text == p;
  }
  bool IsIdent(const char* word, size_t ahead = 0) const {
    const Token& t = Peek(ahead);
    return t.kind == Tok::kIdent && t.text == word;
  }
  [[noreturn]] void Fail(const Token& t, const std::string& problem) const {
    throw IdlError(Loc(t), problem);
  }
  void Expect(const char* punct, const std::string& context) {
    if (!IsPunct(punct)) {
      Fail(Peek(), std::string("expected '") + punct + "' " + context + ", found " +
                       Describe(Peek()));
    }
    Next();
  }
  std::string ExpectIdentifier(const std::string& what) {
    const Token& t = Peek();
    if (t.kind != Tok::kIdent || IsReserved(t.text)) {
      Fail(t, "expected " + what + ", found " + Describe(t));
    }
    Next();
    // IDL escaped identifier: a leading underscore is not part of the name.
    return t.text[0] == '_' ? t.text.substr(1) : t.text;
  }
  static bool IsReserved(const std::string& w) {
    static const char* const kWords[] = {
        "module", "struct", "enum", "typedef", "const", "union", "sequence", "string",
        "boolean", "octet", "char", "short", "long", "unsigned", "float", "double",
        "TRUE", "FALSE", "switch", "case", "default", "interface", "wchar", "wstring"};
    for (const char* k : kWords) {
      if (w == k) return true;
    }
    return false;
  }

  std::string Scope() const {
    std::string s;
    for (const std::string& m : scope_) s += (s.empty() ? "" : "::") + m;
    return s;
  }
  std::string Qualify(const std::string& name) const {
    const std::string s = Scope();
    return s.empty() ? name : s + "::" + name;
  }

  // ---- annotations ----------------------------------------------------------------------
  Annotations ParseAnnotations() {
    Annotations a;
    while (IsPunct("@")) {
      const Token& at = Next();
      if (IsIdent("annotation")) {
        // An annotation declaration: skip its body, it changes nothing on the wire.
        Next();
        ExpectIdentifier("annotation name");
        SkipBalanced("{", "}");
        Expect(";", "after annotation declaration");
        continue;
      }
      std::string name = ExpectIdentifier("annotation name after '@'");
      while (IsPunct("::")) {
        Next();
        name = ExpectIdentifier("annotation name");
      }
      std::vector<Token> args;
      if (IsPunct("(")) args = SkipBalanced("(", ")");
      std::string lower = name;
      std::transform(lower.begin(), lower.end(), lower.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (lower == "key") {
        if (args.empty()) {
          a.key = true;
        } else if (args.size() == 1 && (args[0].text == "TRUE" || args[0].text == "true" ||
                                        args[0].text == "1")) {
          a.key = true;
        } else if (args.size() == 1 && (args[0].text == "FALSE" || args[0].text == "false" ||
                                        args[0].text == "0")) {
          a.key = false;
        } else {
          Fail(at, "@key takes no argument or TRUE/FALSE");
        }
      } else if (lower == "value") {
        Fail(at,
             "@value is not supported: fastddsgen 2.3 ignores it and numbers enumerators "
             "0, 1, 2, ..., so the text would not describe the wire");
      }
      // Every other annotation (@topic, @final, @appendable, @optional, @default, ...) is
      // ignored: Fast DDS 2.9 generated code writes plain CDR regardless.
    }
    return a;
  }

  // Consumes open ... close (nested), returns the tokens between.
  std::vector<Token> SkipBalanced(const char* open, const char* close) {
    const Token& start = Peek();
    Expect(open, "");
    std::vector<Token> inner;
    int depth = 1;
    while (true) {
      if (Peek().kind == Tok::kEnd) Fail(start, std::string("unbalanced '") + open + "'");
      if (IsPunct(open)) ++depth;
      if (IsPunct(close) && --depth == 0) {
        Next();
        return inner;
      }
      inner.push_back(Next());
    }
  }

  // ---- definitions ----------------------------------------------------------------------
  void Definition() {
    const Annotations ann = ParseAnnotations();
    (void)ann;  // annotations on whole definitions (@topic, @final, ...) change nothing here
    const Token& t = Peek();
    if (t.kind != Tok::kIdent) Fail(t, "expected a definition, found " + Describe(t));
    if (t.text == "module") {
      ModuleDef();
    } else if (t.text == "struct") {
      StructDef();
    } else if (t.text == "enum") {
      EnumDef();
    } else if (t.text == "typedef") {
      TypedefDef();
    } else if (t.text == "const") {
      ConstDef();
    } else if (t.text == "union" || t.text == "bitmask" || t.text == "bitset" ||
               t.text == "interface" || t.text == "valuetype" || t.text == "exception" ||
               t.text == "native" || t.text == "abstract" || t.text == "local" ||
               t.text == "custom" || t.text == "eventtype" || t.text == "component" ||
               t.text == "home") {
      Fail(t, "'" + t.text + "' definitions are not supported by pivot_idl_codec");
    } else {
      Fail(t, "expected module, struct, enum, typedef or const, found " + Describe(t));
    }
  }

  void ModuleDef() {
    Next();
    const std::string name = ExpectIdentifier("module name");
    Expect("{", "after module name '" + name + "'");
    scope_.push_back(name);
    while (!IsPunct("}")) {
      if (Peek().kind == Tok::kEnd) Fail(Peek(), "missing '}' closing module '" + name + "'");
      Definition();
    }
    Next();
    scope_.pop_back();
    Expect(";", "after module '" + name + "'");
  }

  Type* NewType(TypeKind kind) {
    reg_->storage_->types.push_back(std::make_unique<Type>());
    Type* t = reg_->storage_->types.back().get();
    t->kind = kind;
    return t;
  }

  void Declare(Type* t, const Token& at) {
    if (reg_->by_name_.count(t->name) != 0 || reg_->constants_.count(t->name) != 0) {
      const Type* prev = reg_->Find(t->name);
      Fail(at, "'" + t->name + "' is already defined" +
                   (prev != nullptr ? " at " + prev->location.ToString() : std::string()));
    }
    reg_->by_name_[t->name] = t;
    reg_->named_.push_back(t);
    added_types.push_back(t->name);
  }

  void StructDef() {
    Next();
    const Token& name_tok = Peek();
    const std::string name = ExpectIdentifier("struct name");
    if (IsPunct(";")) {  // forward declaration
      Next();
      return;
    }
    Type* t = NewType(TypeKind::kStruct);
    t->name = Qualify(name);
    t->location = Loc(name_tok);
    if (IsPunct(":")) {
      Next();
      const Token& base_tok = Peek();
      const Type* base = ResolveTypeName();
      if (base->Resolved().kind != TypeKind::kStruct) {
        Fail(base_tok, "base of struct '" + name + "' must be a struct, '" + base->name +
                           "' is a " + KindName(base->Resolved().kind));
      }
      t->base = &base->Resolved();
    }
    Expect("{", "after struct name '" + name + "'");
    while (!IsPunct("}")) {
      if (Peek().kind == Tok::kEnd) Fail(Peek(), "missing '}' closing struct '" + name + "'");
      MemberDef(t);
    }
    Next();
    Expect(";", "after struct '" + name + "'");
    Declare(t, name_tok);
  }

  void MemberDef(Type* st) {
    const Annotations ann = ParseAnnotations();
    const Type* type = TypeSpec();
    while (true) {
      const Token& name_tok = Peek();
      const std::string member = ExpectIdentifier("member name");
      const Type* full = Declarator(type);
      for (const Member* m : st->AllMembers()) {
        if (m->name == member) {
          Fail(name_tok, "member '" + member + "' already declared in struct '" +
                             st->ShortName() + "' at " + m->location.ToString());
        }
      }
      st->members.push_back(Member{member, full, ann.key, Loc(name_tok)});
      if (IsPunct(",")) {
        Next();
        continue;
      }
      Expect(";", "after member '" + member + "'");
      return;
    }
  }

  // Array dimensions after a declarator name.
  const Type* Declarator(const Type* element) {
    if (!IsPunct("[")) return element;
    Type* arr = NewType(TypeKind::kArray);
    arr->element = element;
    while (IsPunct("[")) {
      const Token& open = Next();
      const int64_t n = ConstExpr();
      if (n <= 0 || n > std::numeric_limits<uint32_t>::max()) {
        Fail(open, "array dimension must be a positive 32-bit integer, got " + std::to_string(n));
      }
      arr->dims.push_back(static_cast<uint32_t>(n));
      Expect("]", "after array dimension");
    }
    return arr;
  }

  void EnumDef() {
    Next();
    const Token& name_tok = Peek();
    const std::string name = ExpectIdentifier("enum name");
    Type* t = NewType(TypeKind::kEnum);
    t->name = Qualify(name);
    t->location = Loc(name_tok);
    Expect("{", "after enum name '" + name + "'");
    while (true) {
      ParseAnnotations();
      const Token& e_tok = Peek();
      const std::string e = ExpectIdentifier("enumerator name");
      for (const Enumerator& prev : t->enumerators) {
        if (prev.name == e) Fail(e_tok, "enumerator '" + e + "' repeated in enum '" + name + "'");
      }
      t->enumerators.push_back({e, static_cast<uint32_t>(t->enumerators.size())});
      if (IsPunct(",")) {
        Next();
        if (IsPunct("}")) break;  // trailing comma
        continue;
      }
      if (IsPunct("}")) break;
      Fail(Peek(), "expected ',' or '}' after enumerator '" + e + "', found " + Describe(Peek()));
    }
    Next();
    Expect(";", "after enum '" + name + "'");
    Declare(t, name_tok);
  }

  void TypedefDef() {
    Next();
    const Type* type = TypeSpec();
    while (true) {
      const Token& name_tok = Peek();
      const std::string name = ExpectIdentifier("typedef name");
      Type* t = NewType(TypeKind::kAlias);
      t->name = Qualify(name);
      t->location = Loc(name_tok);
      t->element = Declarator(type);
      Declare(t, name_tok);
      if (IsPunct(",")) {
        Next();
        continue;
      }
      Expect(";", "after typedef '" + name + "'");
      return;
    }
  }

  void ConstDef() {
    Next();
    const Token& type_tok = Peek();
    const Type* type = TypeSpec();
    const Type& rt = type->Resolved();
    const Token& name_tok = Peek();
    const std::string name = ExpectIdentifier("constant name");
    Expect("=", "after constant name '" + name + "'");
    Constant c;
    c.name = Qualify(name);
    c.type = type;
    c.location = Loc(name_tok);
    const bool integer = rt.IsPrimitive() && rt.kind != TypeKind::kBoolean &&
                         rt.kind != TypeKind::kChar && rt.kind != TypeKind::kFloat32 &&
                         rt.kind != TypeKind::kFloat64;
    if (integer) {
      const Token& expr_tok = Peek();
      c.is_integer = true;
      c.int_value = ConstExpr();
      CheckRange(rt, c.int_value, expr_tok, name);
      c.text = std::to_string(c.int_value);
    } else {
      if (rt.kind == TypeKind::kStruct || rt.kind == TypeKind::kSequence ||
          rt.kind == TypeKind::kArray) {
        Fail(type_tok, "constant '" + name + "' must have a primitive, enum or string type");
      }
      while (!IsPunct(";")) {
        if (Peek().kind == Tok::kEnd) Fail(Peek(), "missing ';' after constant '" + name + "'");
        const Token& t = Next();
        if (!c.text.empty()) c.text += ' ';
        c.text += t.kind == Tok::kString ? "\"" + t.text + "\""
                  : t.kind == Tok::kChar ? "'" + t.text + "'"
                                         : t.text;
      }
    }
    Expect(";", "after constant '" + name + "'");
    if (reg_->by_name_.count(c.name) != 0 || reg_->constants_.count(c.name) != 0) {
      Fail(name_tok, "'" + c.name + "' is already defined");
    }
    added_constants.push_back(c.name);
    reg_->constants_[c.name] = std::move(c);
  }

  void CheckRange(const Type& t, int64_t v, const Token& at, const std::string& name) {
    int64_t lo = std::numeric_limits<int64_t>::min();
    int64_t hi = std::numeric_limits<int64_t>::max();
    switch (t.kind) {
      case TypeKind::kOctet: case TypeKind::kUInt8: lo = 0; hi = 255; break;
      case TypeKind::kInt8: lo = -128; hi = 127; break;
      case TypeKind::kInt16: lo = -32768; hi = 32767; break;
      case TypeKind::kUInt16: lo = 0; hi = 65535; break;
      case TypeKind::kInt32: lo = std::numeric_limits<int32_t>::min();
        hi = std::numeric_limits<int32_t>::max(); break;
      case TypeKind::kUInt32: lo = 0; hi = std::numeric_limits<uint32_t>::max(); break;
      case TypeKind::kUInt64: lo = 0; break;
      default: break;
    }
    if (v < lo || v > hi) {
      Fail(at, "value " + std::to_string(v) + " of constant '" + name + "' does not fit " +
                   KindName(t.kind));
    }
  }

  // ---- types ------------------------------------------------------------------------------
  const Type* Primitive(TypeKind k) const { return reg_->storage_->primitives.at(k); }

  const Type* TypeSpec() {
    const Token& t = Peek();
    if (t.kind == Tok::kPunct && t.text == "::") return ResolveTypeName();
    if (t.kind != Tok::kIdent) Fail(t, "expected a type, found " + Describe(t));
    const std::string& w = t.text;
    struct Simple { const char* word; TypeKind kind; };
    static const Simple kSimple[] = {
        {"boolean", TypeKind::kBoolean}, {"octet", TypeKind::kOctet},
        {"char", TypeKind::kChar},       {"short", TypeKind::kInt16},
        {"float", TypeKind::kFloat32},   {"double", TypeKind::kFloat64},
        {"int8", TypeKind::kInt8},       {"uint8", TypeKind::kUInt8},
        {"int16", TypeKind::kInt16},     {"uint16", TypeKind::kUInt16},
        {"int32", TypeKind::kInt32},     {"uint32", TypeKind::kUInt32},
        {"int64", TypeKind::kInt64},     {"uint64", TypeKind::kUInt64}};
    for (const Simple& s : kSimple) {
      if (w == s.word) {
        Next();
        return Primitive(s.kind);
      }
    }
    if (w == "long") {
      Next();
      if (IsIdent("double")) Fail(t, "'long double' is not supported");
      if (IsIdent("long")) {
        Next();
        return Primitive(TypeKind::kInt64);
      }
      return Primitive(TypeKind::kInt32);
    }
    if (w == "unsigned") {
      Next();
      if (IsIdent("short")) {
        Next();
        return Primitive(TypeKind::kUInt16);
      }
      if (IsIdent("long")) {
        Next();
        if (IsIdent("long")) {
          Next();
          return Primitive(TypeKind::kUInt64);
        }
        return Primitive(TypeKind::kUInt32);
      }
      Fail(Peek(), "expected 'short' or 'long' after 'unsigned', found " + Describe(Peek()));
    }
    if (w == "string") {
      Next();
      Type* s = NewType(TypeKind::kString);
      if (IsPunct("<")) {
        const Token& open = Next();
        const int64_t n = TemplateBound();
        if (n <= 0 || n > std::numeric_limits<uint32_t>::max()) {
          Fail(open, "string bound must be a positive 32-bit integer, got " + std::to_string(n));
        }
        s->bound = static_cast<uint32_t>(n);
        ExpectClosingAngle("after string bound");
      }
      return s;
    }
    if (w == "sequence") {
      Next();
      Expect("<", "after 'sequence'");
      Type* s = NewType(TypeKind::kSequence);
      s->element = TypeSpec();
      if (IsPunct(",")) {
        const Token& comma = Next();
        const int64_t n = TemplateBound();
        if (n <= 0 || n > std::numeric_limits<uint32_t>::max()) {
          Fail(comma, "sequence bound must be a positive 32-bit integer, got " + std::to_string(n));
        }
        s->bound = static_cast<uint32_t>(n);
      }
      ExpectClosingAngle("closing 'sequence<'");
      return s;
    }
    if (w == "wchar" || w == "wstring" || w == "fixed" || w == "any" || w == "Object" ||
        w == "map" || w == "ValueBase") {
      Fail(t, "type '" + w + "' is not supported by pivot_idl_codec");
    }
    if (IsReserved(w)) Fail(t, "expected a type, found " + Describe(t));
    return ResolveTypeName();
  }

  // '>' closing a template; a '>>' token closes two (sequence<sequence<long>>).
  void ExpectClosingAngle(const std::string& context) {
    if (IsPunct(">")) {
      Next();
      return;
    }
    if (IsPunct(">>")) {
      // Split the token: leave one '>' for the enclosing template.
      tokens_[pos_].text = ">";
      ++tokens_[pos_].column;
      return;
    }
    Fail(Peek(), "expected '>' " + context + ", found " + Describe(Peek()));
  }

  struct ScopedName {
    bool absolute = false;
    std::string text;  // as written, without leading "::"
    Token first;
  };

  ScopedName ParseScopedName() {
    ScopedName n;
    n.first = Peek();
    if (IsPunct("::")) {
      Next();
      n.absolute = true;
    }
    n.text = ExpectIdentifier("a name");
    while (IsPunct("::")) {
      Next();
      n.text += "::" + ExpectIdentifier("a name after '::'");
    }
    return n;
  }

  // IDL scope rule: look in the current module, then each enclosing one, then global.
  template <typename Map>
  auto Lookup(const Map& map, const ScopedName& n) const -> decltype(&map.begin()->second) {
    if (n.absolute) {
      auto it = map.find(n.text);
      return it == map.end() ? nullptr : &it->second;
    }
    for (size_t depth = scope_.size() + 1; depth-- > 0;) {
      std::string candidate;
      for (size_t i = 0; i < depth; ++i) candidate += scope_[i] + "::";
      candidate += n.text;
      auto it = map.find(candidate);
      if (it != map.end()) return &it->second;
    }
    return nullptr;
  }

  const Type* ResolveTypeName() {
    const ScopedName n = ParseScopedName();
    const Type* const* found = Lookup(reg_->by_name_, n);
    if (found == nullptr) {
      if (Lookup(reg_->constants_, n) != nullptr) {
        Fail(n.first, "'" + n.text + "' is a constant, not a type");
      }
      throw UnresolvedName(Loc(n.first), "unknown type '" + (n.absolute ? "::" : std::string()) +
                                             n.text + "' (not declared before this point" +
                                             (scope_.empty() ? "" : " in scope " + Scope()) + ")");
    }
    return *found;
  }

  // ---- constant expressions ---------------------------------------------------------------
  int64_t ConstExpr() { return OrExpr(); }
  int64_t TemplateBound() {
    in_template_bound_ = true;
    const int64_t v = ConstExpr();
    in_template_bound_ = false;
    return v;
  }

  int64_t OrExpr() {
    int64_t v = XorExpr();
    while (IsPunct("|")) {
      Next();
      v |= XorExpr();
    }
    return v;
  }
  int64_t XorExpr() {
    int64_t v = AndExpr();
    while (IsPunct("^")) {
      Next();
      v ^= AndExpr();
    }
    return v;
  }
  int64_t AndExpr() {
    int64_t v = ShiftExpr();
    while (IsPunct("&")) {
      Next();
      v &= ShiftExpr();
    }
    return v;
  }
  int64_t ShiftExpr() {
    int64_t v = AddExpr();
    while (IsPunct("<<") || (IsPunct(">>") && !in_template_bound_)) {
      const Token& op = Next();
      const int64_t r = AddExpr();
      if (r < 0 || r > 62) Fail(op, "shift count out of range");
      v = op.text == "<<" ? static_cast<int64_t>(static_cast<uint64_t>(v) << r) : v >> r;
    }
    return v;
  }
  int64_t AddExpr() {
    int64_t v = MulExpr();
    while (IsPunct("+") || IsPunct("-")) {
      const Token& op = Next();
      const int64_t r = MulExpr();
      int64_t out = 0;
      const bool overflow = op.text == "+" ? __builtin_add_overflow(v, r, &out)
                                           : __builtin_sub_overflow(v, r, &out);
      if (overflow) Fail(op, "integer overflow in constant expression");
      v = out;
    }
    return v;
  }
  int64_t MulExpr() {
    int64_t v = UnaryExpr();
    while (IsPunct("*") || IsPunct("/") || IsPunct("%")) {
      const Token& op = Next();
      const int64_t r = UnaryExpr();
      if (op.text == "*") {
        int64_t out = 0;
        if (__builtin_mul_overflow(v, r, &out)) Fail(op, "integer overflow in constant expression");
        v = out;
      } else {
        if (r == 0) Fail(op, "division by zero in constant expression");
        v = op.text == "/" ? v / r : v % r;
      }
    }
    return v;
  }
  int64_t UnaryExpr() {
    if (IsPunct("-")) {
      Next();
      return -UnaryExpr();
    }
    if (IsPunct("+")) {
      Next();
      return UnaryExpr();
    }
    if (IsPunct("~")) {
      Next();
      return ~UnaryExpr();
    }
    return Primary();
  }
  int64_t Primary() {
    const Token& t = Peek();
    if (t.kind == Tok::kInt) {
      Next();
      if (t.int_value > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
        Fail(t, "integer literal too large");
      }
      return static_cast<int64_t>(t.int_value);
    }
    if (IsPunct("(")) {
      Next();
      const bool saved = in_template_bound_;
      in_template_bound_ = false;
      const int64_t v = ConstExpr();
      in_template_bound_ = saved;
      Expect(")", "in constant expression");
      return v;
    }
    if (t.kind == Tok::kIdent || IsPunct("::")) {
      const ScopedName n = ParseScopedName();
      const Constant* c = Lookup(reg_->constants_, n);
      if (c == nullptr) {
        throw UnresolvedName(Loc(n.first), "unknown constant '" + n.text + "'");
      }
      if (!c->is_integer) Fail(n.first, "constant '" + n.text + "' is not an integer");
      return c->int_value;
    }
    Fail(t, "expected an integer constant expression, found " + Describe(t));
  }

  TypeRegistry* reg_;
  std::string file_;
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  std::vector<std::string> scope_;
  // Inside string<...> or sequence<..., N> a '>>' closes templates instead of shifting.
  bool in_template_bound_ = false;
};

TypeRegistry::TypeRegistry() : storage_(std::make_unique<Storage>()) {
  const TypeKind kinds[] = {TypeKind::kBoolean, TypeKind::kOctet,  TypeKind::kChar,
                            TypeKind::kInt8,    TypeKind::kUInt8,  TypeKind::kInt16,
                            TypeKind::kUInt16,  TypeKind::kInt32,  TypeKind::kUInt32,
                            TypeKind::kInt64,   TypeKind::kUInt64, TypeKind::kFloat32,
                            TypeKind::kFloat64};
  for (TypeKind k : kinds) {
    storage_->types.push_back(std::make_unique<Type>());
    Type* t = storage_->types.back().get();
    t->kind = k;
    t->name = KindName(k);
    storage_->primitives[k] = t;
  }
}

TypeRegistry::TypeRegistry(TypeRegistry&&) noexcept = default;
TypeRegistry& TypeRegistry::operator=(TypeRegistry&&) noexcept = default;
TypeRegistry::~TypeRegistry() = default;

TypeRegistry TypeRegistry::FromSources(const std::vector<IdlSource>& sources) {
  TypeRegistry reg;
  std::vector<const IdlSource*> pending;
  for (const IdlSource& s : sources) pending.push_back(&s);
  std::optional<UnresolvedName> first_error;
  while (!pending.empty()) {
    std::vector<const IdlSource*> deferred;
    first_error.reset();
    for (const IdlSource* s : pending) {
      const size_t mark_types = reg.storage_->types.size();
      const size_t mark_named = reg.named_.size();
      Parser parser(&reg, *s);
      try {
        parser.Run();
      } catch (const UnresolvedName& e) {
        for (const std::string& n : parser.added_types) reg.by_name_.erase(n);
        for (const std::string& n : parser.added_constants) reg.constants_.erase(n);
        reg.named_.resize(mark_named);
        reg.storage_->types.resize(mark_types);
        if (!first_error) first_error = e;
        deferred.push_back(s);
      }
    }
    if (deferred.size() == pending.size()) throw IdlError(*first_error);
    pending = std::move(deferred);
  }
  return reg;
}

TypeRegistry TypeRegistry::FromProjectIdl() {
  std::vector<IdlSource> sources;
  for (const pivot::idl::IdlFile& f : pivot::idl::IdlFiles()) {
    sources.push_back({std::string(f.name), std::string(f.text)});
  }
  return FromSources(sources);
}

const TypeRegistry& ProjectTypes() {
  static const TypeRegistry registry = TypeRegistry::FromProjectIdl();
  return registry;
}

namespace {
std::string_view StripGlobal(std::string_view name) {
  if (name.substr(0, 2) == "::") name.remove_prefix(2);
  return name;
}
}  // namespace

const Type* TypeRegistry::Find(std::string_view name) const {
  auto it = by_name_.find(StripGlobal(name));
  return it == by_name_.end() ? nullptr : it->second;
}

const Type& TypeRegistry::Get(std::string_view name) const {
  const Type* t = Find(name);
  if (t != nullptr) return *t;
  // Suggest types whose short name matches, the usual mistake being a missing module.
  std::string wanted(StripGlobal(name));
  const size_t pos = wanted.rfind("::");
  const std::string short_name = pos == std::string::npos ? wanted : wanted.substr(pos + 2);
  std::string hint;
  for (const Type* n : named_) {
    if (n->ShortName() == short_name) hint += (hint.empty() ? "" : ", ") + n->name;
  }
  throw std::invalid_argument("unknown IDL type '" + std::string(name) + "'" +
                              (hint.empty() ? std::string() : " (did you mean " + hint + "?)"));
}

const Constant* TypeRegistry::FindConstant(std::string_view name) const {
  auto it = constants_.find(StripGlobal(name));
  return it == constants_.end() ? nullptr : &it->second;
}

std::vector<const Type*> TypeRegistry::Structs() const {
  std::vector<const Type*> out;
  for (const Type* t : named_) {
    if (t->kind == TypeKind::kStruct) out.push_back(t);
  }
  return out;
}

std::string TypeRegistry::DdsTypeName(const Type& type) { return type.name; }

}  // namespace pivot::idl_codec
