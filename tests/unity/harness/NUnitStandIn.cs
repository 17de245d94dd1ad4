// The subset of NUnit's API that unity_package/Tests uses, for running those tests under Mono here
// (Unity's Test Framework supplies the real NUnit inside Unity). The assertions are real: each one
// checks its condition and throws AssertionException with a message when it fails.
using System;
using System.Collections.Generic;

namespace NUnit.Framework
{
    [AttributeUsage(AttributeTargets.Class)] public sealed class TestFixtureAttribute : Attribute { }
    [AttributeUsage(AttributeTargets.Method)] public sealed class TestAttribute : Attribute { }
    [AttributeUsage(AttributeTargets.Method)] public sealed class OneTimeSetUpAttribute : Attribute { }
    [AttributeUsage(AttributeTargets.Method)] public sealed class OneTimeTearDownAttribute : Attribute { }

    public delegate void TestDelegate();

    public class AssertionException : Exception { public AssertionException(string m) : base(m) { } }
    public class IgnoreException : Exception { public IgnoreException(string m) : base(m) { } }

    public static class Assert
    {
        static string With(string message, string detail) { return string.IsNullOrEmpty(message) ? detail : message + ": " + detail; }

        public static void Fail(string message) { throw new AssertionException(message); }
        public static void Ignore(string message) { throw new IgnoreException(message); }

        public static void IsTrue(bool condition, string message = null) { if (!condition) Fail(With(message, "expected true")); }
        public static void IsFalse(bool condition, string message = null) { if (condition) Fail(With(message, "expected false")); }
        public static void IsNull(object o, string message = null) { if (o != null) Fail(With(message, "expected null, got " + o)); }
        public static void IsNotNull(object o, string message = null) { if (o == null) Fail(With(message, "expected non-null")); }

        public static void AreEqual(object expected, object actual, string message = null)
        {
            if (!Equals(expected, actual)) Fail(With(message, "expected <" + expected + "> but was <" + actual + ">"));
        }

        public static void AreSame(object expected, object actual, string message = null)
        {
            if (!ReferenceEquals(expected, actual)) Fail(With(message, "expected the same object as <" + expected + "> but was <" + actual + ">"));
        }

        public static void AreNotEqual(object expected, object actual, string message = null)
        {
            if (Equals(expected, actual)) Fail(With(message, "expected anything but <" + expected + ">"));
        }

        public static void AreEqual(double expected, double actual, double delta, string message = null)
        {
            if (!(Math.Abs(expected - actual) <= delta))
                Fail(With(message, "expected " + expected + " +/- " + delta + " but was " + actual));
        }

        public static void Less(double a, double b, string message = null) { if (!(a < b)) Fail(With(message, "expected " + a + " < " + b)); }
        public static void Greater(double a, double b, string message = null) { if (!(a > b)) Fail(With(message, "expected " + a + " > " + b)); }
        public static void LessOrEqual(double a, double b, string message = null) { if (!(a <= b)) Fail(With(message, "expected " + a + " <= " + b)); }

        public static T Throws<T>(TestDelegate code, string message = null) where T : Exception
        {
            try
            {
                code();
            }
            catch (T e)
            {
                if (e.GetType() != typeof(T)) Fail(With(message, "expected " + typeof(T).Name + ", got " + e.GetType().Name + ": " + e.Message));
                return e;
            }
            catch (Exception e)
            {
                Fail(With(message, "expected " + typeof(T).Name + ", got " + e.GetType().Name + ": " + e.Message));
            }
            Fail(With(message, "expected " + typeof(T).Name + ", nothing was thrown"));
            return null;
        }

        public static void That(bool condition, string message = null) { IsTrue(condition, message); }
    }

    public static class StringAssert
    {
        public static void Contains(string expected, string actual, string message = null)
        {
            if (actual == null || actual.IndexOf(expected, StringComparison.Ordinal) < 0)
                Assert.Fail((message == null ? "" : message + ": ") + "expected a string containing \"" + expected + "\" but was \"" + actual + "\"");
        }
    }
}
