#include "drivers/ati/common/xml.h"

#include <gtest/gtest.h>

namespace samara::drivers::ati {
namespace {

TEST(XmlTest, ParsesElementsAttributesEntitiesAndComments) {
  const char* text =
      "\xEF\xBB\xBF<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<!-- a comment -->\n"
      "<root a=\"1\" b='two &amp; &quot;3&quot;' c = \"&lt;&gt;&apos;&#65;&#x42;\">\n"
      "  <child Name=\"Fx\"/>\n"
      "  <child Name='Fy'>text &amp; more<![CDATA[<raw>]]></child>\n"
      "  <!-- inside -->\n"
      "</root>\n<!-- trailing -->\n";
  auto doc = ParseXml(text, "t.xml");
  ASSERT_TRUE(doc.ok()) << doc.status().ToString();
  EXPECT_EQ(doc->name, "root");
  EXPECT_EQ(*doc->Attribute("a"), "1");
  EXPECT_EQ(*doc->Attribute("b"), "two & \"3\"");
  EXPECT_EQ(*doc->Attribute("c"), "<>'AB");
  EXPECT_EQ(doc->Attribute("d"), nullptr);
  ASSERT_EQ(doc->children.size(), 2u);
  EXPECT_EQ(doc->children[0].line, 4);
  EXPECT_EQ(doc->children[0].column, 3);
  EXPECT_EQ(doc->children[1].text, "text & more<raw>");
  EXPECT_EQ(doc->Child("child")->Attribute("Name")->compare("Fx"), 0);
  EXPECT_EQ(doc->Child("none"), nullptr);
}

struct BadCase {
  const char* text;
  const char* where;  // expected "line:col" in the message
  const char* what;
};

TEST(XmlTest, RejectsMalformedInputNamingLineAndColumn) {
  const BadCase cases[] = {
      {"", "1:1", "no root"},
      {"<a>", "1:3", "never closed"},
      {"<a></b>", "1:6", "closed by another name"},
      {"<a>\n<b x=1/></a>", "2:6", "quoted"},
      {"<a x='1' x='2'/>", "1:1", "duplicate"},
      {"<a x='1'y='2'/>", "1:9", "whitespace"},
      {"<a>&bogus;</a>", "1:4", "unknown entity"},
      {"<a>&amp</a>", "1:4", "entity"},
      {"<a>&#0;</a>", "1:4", "not a character"},
      {"<a>&#xD800;</a>", "1:4", "not a character"},
      {"<a x='<'/>", "1:1", "'<'"},
      {"<a/><b/>", "1:5", "after the root"},
      {"text<a/>", "1:1", "before the root"},
      {"<!DOCTYPE a><a/>", "1:1", "DTD"},
      {"<a><!-- x -- y --></a>", "1:4", "'--'"},
      {"<a><!-- x </a>", "1:8", "unterminated comment"},
      {"<a x='1", "1:7", "malformed attribute"},
      {"<1a/>", "1:2", "element name"},
      {"<a><![CDATA[x</a>", "1:13", "CDATA"},
      {"<?xml version='1.0'", "1:1", "processing instruction"},
      {"<a>x]]>y</a>", "1:4", "']]>'"},
      {"<!DOCTYPE a [<!ENTITY x SYSTEM 'file:///etc/passwd'>]><a>&x;</a>", "1:1", "DTD"},
      {"<a>&x;</a>", "1:4", "unknown entity"},
      {"<a/>tail", "1:5", "after the root"},
  };
  for (const auto& c : cases) {
    auto doc = ParseXml(c.text, "bad.xml");
    ASSERT_FALSE(doc.ok()) << c.text;
    EXPECT_EQ(doc.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(doc.status().message().find(std::string("bad.xml:") + c.where), std::string::npos)
        << c.text << " -> " << doc.status().message();
    EXPECT_NE(doc.status().message().find(c.what), std::string::npos)
        << c.text << " -> " << doc.status().message();
  }
}

TEST(XmlTest, DeepNestingIsAnErrorNotAStackOverflow) {
  std::string deep;
  for (int i = 0; i < 100000; ++i) deep += "<a>";
  for (int i = 0; i < 100000; ++i) deep += "</a>";
  auto doc = ParseXml(deep, "deep.xml");
  EXPECT_EQ(doc.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(doc.status().message().find("deeper than 64"), std::string::npos);
}

}  // namespace
}  // namespace samara::drivers::ati
