// Checks the C# declarations of unity_package/Runtime/Native against runtime_cpp's swimkit.h, parsed
// from its text: every SWK_EXPORT function has a P/Invoke of the same name, parameter count and
// matching types (and no P/Invoke lacks a function); every struct's fields match by name, order, type,
// offset and size (C layout rules for x86-64 / arm64); every enum value and #define constant matches.
// Check() returns the list of mismatches; the tests assert it is empty for the real header and that it
// catches deliberately broken copies of it.
using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using System.Reflection;
using System.Runtime.InteropServices;
using System.Text.RegularExpressions;
using NUnit.Framework;
using Swimkit.Native;

namespace Swimkit.Harness
{
    public static class HeaderChecker
    {
        static readonly Dictionary<string, Type> Structs = new Dictionary<string, Type>
        {
            { "swk_pose2", typeof(SwkPose2) }, { "swk_transform2", typeof(SwkTransform2) },
            { "swk_controller_info", typeof(SwkControllerInfo) }, { "swk_link_shape", typeof(SwkLinkShape) },
            { "swk_joint_desc", typeof(SwkJointDesc) }, { "swk_controller_options", typeof(SwkControllerOptions) },
            { "swk_swimmer_desc", typeof(SwkSwimmerDesc) }, { "swk_school_params", typeof(SwkSchoolParams) },
            { "swk_body_steering", typeof(SwkBodySteering) }, { "swk_path_following", typeof(SwkPathFollowing) }, { "swk_contact_stats", typeof(SwkContactStats) },
            { "swk_world_stats", typeof(SwkWorldStats) }, { "swk_swimmer_status", typeof(SwkSwimmerStatus) },
            { "swk_event", typeof(SwkEvent) }, { "swk_lod_band", typeof(SwkLodBand) },
        };
        static readonly Dictionary<string, Type> Enums = new Dictionary<string, Type>
        {
            { "SWK_KIND_", typeof(SwkControllerKind) }, { "SWK_CAP_", typeof(SwkCapabilities) },
            { "SWK_STATUS_", typeof(SwkSwimmerFlags) }, { "SWK_EVENT_", typeof(SwkEventType) }, { "SWK_", typeof(SwkStatus) },
        };
        static readonly Dictionary<string, string> Defines = new Dictionary<string, string>
        {
            { "SWK_API_VERSION", "ApiVersion" }, { "SWK_CONTRACT_VERSION", "ContractVersion" },
            { "SWK_CONTRACT_VERSION_MIN", "ContractVersionMin" }, { "SWK_POSITION_LIMIT", "PositionLimit" },
            { "SWK_STATE_LIMIT", "StateLimit" }, { "SWK_MAX_TICKS_PER_STEP", "MaxTicksPerStep" }, { "SWK_MAX_EVENTS", "MaxEvents" },
            { "SWK_MAX_MODEL_BYTES", "MaxModelBytes" }, { "SWK_MAX_INTRA_OP_THREADS", "MaxIntraOpThreads" },
            { "SWK_MAX_SWIMMERS", "MaxSwimmers" }, { "SWK_MAX_OBSTACLES", "MaxObstacles" }, { "SWK_MAX_PATH_POINTS", "MaxPathPoints" },
            { "SWK_MAX_SPEED", "MaxSpeed" }, { "SWK_MAX_ARRIVAL_RADIUS", "MaxArrivalRadius" }, { "SWK_MAX_STEP_DT", "MaxStepDt" },
            { "SWK_MAX_AVOID_WEIGHT", "MaxAvoidWeight" }, { "SWK_MAX_AVOID_DISTANCE", "MaxAvoidDistance" },
            { "SWK_MIN_DISTANCE", "MinDistance" }, { "SWK_MIN_DIRECTION_LENGTH", "MinDirectionLength" },
            { "SWK_MAX_LOOKAHEAD", "MaxLookahead" }, { "SWK_MAX_CATCH_UP", "MaxCatchUp" }, { "SWK_MAX_LOD_BANDS", "MaxLodBands" },
            { "SWK_MAX_LOD_DIVISOR", "MaxLodDivisor" }, { "SWK_MAX_LOD_DISTANCE", "MaxLodDistance" },
        };

        static string StripComments(string s)
        {
            s = Regex.Replace(s, @"/\*.*?\*/", " ", RegexOptions.Singleline);
            return Regex.Replace(s, @"//[^\n]*", " ");
        }

        static string Norm(string cType) { return Regex.Replace(cType.Replace("const", " "), @"\s+", " ").Replace(" *", "*").Trim(); }

        // The C# types a C parameter type may be declared as.
        static Type[] Accepts(string cType, bool isReturn)
        {
            string t = Norm(cType);
            switch (t)
            {
                case "void": return new[] { typeof(void) };
                case "float": return new[] { typeof(float) };
                case "double": return new[] { typeof(double) };
                case "int32_t": return new[] { typeof(int) };
                case "uint32_t": return new[] { typeof(uint) };
                case "size_t": return new[] { typeof(UIntPtr) };
                case "swk_id": return new[] { typeof(ulong) };
                case "swk_status": return new[] { typeof(SwkStatus) };
                case "swk_world*": return new[] { typeof(WorldHandle), typeof(IntPtr) };
                case "swk_controller*": return new[] { typeof(ControllerHandle), typeof(IntPtr) };
                case "swk_world**": return new[] { typeof(WorldHandle).MakeByRefType() };
                case "swk_controller**": return new[] { typeof(ControllerHandle).MakeByRefType() };
                case "swk_id*": return new[] { typeof(ulong).MakeByRefType(), typeof(ulong[]) };
                case "size_t*": return new[] { typeof(UIntPtr).MakeByRefType() };
                case "uint32_t*": return new[] { typeof(uint).MakeByRefType() };
                case "float*": return new[] { typeof(float[]) };
                case "char*": return isReturn ? new[] { typeof(IntPtr) } : new[] { typeof(byte[]) };
                case "void*": return new[] { typeof(byte[]) };
            }
            Type s;
            if (Structs.TryGetValue(t, out s)) return new[] { s };
            if (t.EndsWith("*") && Structs.TryGetValue(t.TrimEnd('*'), out s)) return new[] { s.MakeByRefType(), s.MakeArrayType() };
            return new Type[0];
        }

        static Type FieldType(string cType)
        {
            switch (Norm(cType))
            {
                case "float": return typeof(float);
                case "double": return typeof(double);
                case "int32_t": return typeof(int);
                case "uint32_t": return typeof(uint);
                case "uint64_t": case "swk_id": return typeof(ulong);
                case "size_t": return typeof(UIntPtr);
                case "swk_controller_kind": return typeof(SwkControllerKind);
                case "void*": case "float*": return typeof(IntPtr);
            }
            Type s;
            return Structs.TryGetValue(Norm(cType), out s) ? s : null;
        }

        // Size and alignment of a C field type on an LP64 target.
        static int CSize(Type t, out int align)
        {
            if (t.IsEnum) t = Enum.GetUnderlyingType(t);
            if (t == typeof(float) || t == typeof(int) || t == typeof(uint)) { align = 4; return 4; }
            if (t == typeof(double) || t == typeof(ulong) || t == typeof(IntPtr) || t == typeof(UIntPtr)) { align = 8; return 8; }
            align = 1;
            return -1;
        }

        public static List<string> Check(string header)
        {
            var errors = new List<string>();
            string h = StripComments(header);
            var layouts = new Dictionary<string, int[]>();   // struct -> { size, align }

            // Structs, in header order (a struct is laid out before those that nest it).
            foreach (Match m in Regex.Matches(h, @"typedef struct (\w+)\s*\{(.*?)\}\s*(\w+)\s*;", RegexOptions.Singleline))
            {
                string name = m.Groups[1].Value;
                Type cs;
                if (!Structs.TryGetValue(name, out cs)) { errors.Add("struct " + name + " has no C# mirror"); continue; }
                var fields = new List<KeyValuePair<string, string>>();
                foreach (string decl in m.Groups[2].Value.Split(';').Select(d => d.Trim()).Where(d => d.Length > 0))
                {
                    string first = Regex.Match(decl, @"^((?:const\s+)?\w+\s*\**)\s*(.*)$", RegexOptions.Singleline).Groups[1].Value;
                    string names = decl.Substring(first.Length);
                    foreach (string n in names.Split(',').Select(x => x.Trim()))
                    {
                        string ptr = new string('*', n.Count(ch => ch == '*'));
                        fields.Add(new KeyValuePair<string, string>(n.Trim('*', ' '), first + ptr));
                    }
                }
                FieldInfo[] csFields = cs.GetFields(BindingFlags.Public | BindingFlags.Instance)
                    .OrderBy(fi => (long)Marshal.OffsetOf(cs, fi.Name)).ToArray();
                if (csFields.Length != fields.Count)
                {
                    errors.Add(name + ": header has " + fields.Count + " fields, C# has " + csFields.Length);
                    continue;
                }
                int offset = 0, maxAlign = 1;
                for (int i = 0; i < fields.Count; i++)
                {
                    string fname = fields[i].Key;
                    Type want = FieldType(fields[i].Value);
                    if (csFields[i].Name != fname) errors.Add(name + " field " + i + ": header '" + fname + "', C# '" + csFields[i].Name + "'");
                    Type got = csFields[i].FieldType;
                    bool typeOk = want != null && (got == want || (got.IsEnum && want.IsPrimitive && Enum.GetUnderlyingType(got) == want));
                    if (!typeOk) errors.Add(name + "." + fname + ": header type '" + Norm(fields[i].Value) + "', C# " + got.Name);
                    int align, size;
                    int[] nested;
                    if (want != null && layouts.TryGetValue(Norm(fields[i].Value), out nested)) { size = nested[0]; align = nested[1]; }
                    else size = CSize(want ?? got, out align);
                    offset = (offset + align - 1) / align * align;
                    long csOffset = (long)Marshal.OffsetOf(cs, csFields[i].Name);
                    if (csOffset != offset) errors.Add(name + "." + fname + ": C offset " + offset + ", C# " + csOffset);
                    offset += size;
                    maxAlign = Math.Max(maxAlign, align);
                }
                int total = (offset + maxAlign - 1) / maxAlign * maxAlign;
                layouts[name] = new[] { total, maxAlign };
                if (Marshal.SizeOf(cs) != total) errors.Add(name + ": C size " + total + ", C# " + Marshal.SizeOf(cs));
            }
            foreach (string s in Structs.Keys.Where(s => !layouts.ContainsKey(s) && !errors.Any(e => e.StartsWith(s + ":"))))
                errors.Add("C# mirrors struct " + s + ", which the header does not define");

            // Enum values (named and anonymous enums).
            var seen = new HashSet<string>();
            foreach (Match m in Regex.Matches(h, @"enum\s*\w*\s*\{(.*?)\}", RegexOptions.Singleline))
                foreach (Match v in Regex.Matches(m.Groups[1].Value, @"(SWK_\w+)\s*=\s*(\d+)"))
                {
                    string cname = v.Groups[1].Value;
                    long value = long.Parse(v.Groups[2].Value);
                    string prefix = Enums.Keys.First(p => cname.StartsWith(p));
                    Type e = Enums[prefix];
                    string member = string.Concat(cname.Substring(prefix.Length).Split('_').Select(w => w.Substring(0, 1) + w.Substring(1).ToLowerInvariant()));
                    seen.Add(e.Name + "." + member);
                    if (!Enum.GetNames(e).Contains(member)) { errors.Add(cname + " has no " + e.Name + "." + member); continue; }
                    long csValue = Convert.ToInt64(Enum.Parse(e, member));
                    if (csValue != value) errors.Add(cname + " = " + value + ", " + e.Name + "." + member + " = " + csValue);
                }
            foreach (Type e in Enums.Values)
                foreach (string n in Enum.GetNames(e))
                    if (!seen.Contains(e.Name + "." + n) && !(n == "None" && e.IsDefined(typeof(FlagsAttribute), false)))
                        errors.Add(e.Name + "." + n + " is not in the header");

            // #define constants: each one the header defines has a SwkConstants mirror of the same value (a
            // float literal compared as float, an integer one exactly; a u suffix is unsigned).
            foreach (var d in Defines)
            {
                Match m = Regex.Match(h, @"#define\s+" + d.Key + @"\s+([0-9.eE+-]+)([fFuU]?)(?![\w.])");
                object cs = typeof(SwkConstants).GetField(d.Value).GetValue(null);
                if (!m.Success) { errors.Add(d.Key + " is not defined in the header"); continue; }
                double value = double.Parse(m.Groups[1].Value, System.Globalization.CultureInfo.InvariantCulture);
                bool isFloat = m.Groups[2].Value.ToLowerInvariant() == "f" || m.Groups[1].Value.IndexOfAny(new[] { '.', 'e', 'E' }) >= 0;
                bool same = isFloat ? cs is float && (float)value == (float)cs
                                    : !(cs is float) && !(cs is double) && value == Convert.ToDouble(cs);
                if (!same) errors.Add(d.Key + " = " + m.Groups[1].Value + m.Groups[2].Value + ", SwkConstants." + d.Value + " = " + cs);
            }
            foreach (Match m in Regex.Matches(h, @"#define\s+(SWK_\w+)\s+[0-9]"))
                if (!Defines.ContainsKey(m.Groups[1].Value)) errors.Add(m.Groups[1].Value + " has no SwkConstants mirror");

            // Functions.
            var methods = typeof(NativeMethods).GetMethods(BindingFlags.Public | BindingFlags.Static)
                .Where(mi => mi.GetCustomAttributes(typeof(DllImportAttribute), false).Length > 0).ToDictionary(mi => mi.Name);
            var declared = new HashSet<string>();
            foreach (Match m in Regex.Matches(h, @"SWK_EXPORT\s+([\w\s\*]+?)\s*\b(swk_\w+)\s*\(([^)]*)\)\s*;", RegexOptions.Singleline))
            {
                string ret = m.Groups[1].Value, name = m.Groups[2].Value, args = m.Groups[3].Value.Trim();
                declared.Add(name);
                MethodInfo mi;
                if (!methods.TryGetValue(name, out mi)) { errors.Add(name + " has no P/Invoke"); continue; }
                var dll = (DllImportAttribute)mi.GetCustomAttributes(typeof(DllImportAttribute), false)[0];
                if (dll.CallingConvention != CallingConvention.Cdecl) errors.Add(name + ": not Cdecl");
                if (!Accepts(ret, true).Contains(mi.ReturnType)) errors.Add(name + ": returns '" + Norm(ret) + "', C# " + mi.ReturnType.Name);
                string[] cparams = args == "void" || args.Length == 0 ? new string[0] : args.Split(',').Select(a => a.Trim()).ToArray();
                ParameterInfo[] ps = mi.GetParameters();
                if (ps.Length != cparams.Length) { errors.Add(name + ": " + cparams.Length + " parameters, C# " + ps.Length); continue; }
                for (int i = 0; i < ps.Length; i++)
                {
                    string ctype = Regex.Replace(cparams[i], @"\b\w+$", "");
                    if (!Accepts(ctype, false).Contains(ps[i].ParameterType))
                        errors.Add(name + " parameter " + i + ": '" + Norm(ctype) + "', C# " + ps[i].ParameterType.Name);
                }
            }
            foreach (string n in methods.Keys.Where(n => !declared.Contains(n))) errors.Add("P/Invoke " + n + " is not in the header");
            return errors;
        }
    }

    [TestFixture]
    public class HeaderConsistencyTests
    {
        static string Header
        {
            get
            {
                string p = Environment.GetEnvironmentVariable("SWIMKIT_HEADER");
                if (string.IsNullOrEmpty(p) || !File.Exists(p)) Assert.Fail("SWIMKIT_HEADER must name runtime_cpp/include/swimkit/swimkit.h");
                return File.ReadAllText(p);
            }
        }

        [Test]
        public void PInvokeMatchesTheHeader()
        {
            List<string> errors = HeaderChecker.Check(Header);
            Assert.AreEqual(0, errors.Count, string.Join("; ", errors));
        }

        [Test]
        public void TheHeaderParsesIntoEveryDeclaration()
        {
            // Every SWK_EXPORT but the three in its #define lines declares a function; the parser must see each.
            int exported = Regex.Matches(Header, @"SWK_EXPORT").Count - 3;
            int pinvokes = typeof(NativeMethods).GetMethods().Count(m => m.GetCustomAttributes(typeof(DllImportAttribute), false).Length > 0);
            Assert.Greater(exported, 40);
            Assert.AreEqual(exported, pinvokes, "one P/Invoke per exported function");
        }

        static void Catches(string from, string to, string expected)
        {
            string h = Header;
            Assert.IsTrue(h.Contains(from), "the header still holds '" + from + "'");
            List<string> errors = HeaderChecker.Check(h.Replace(from, to));
            Assert.IsTrue(errors.Any(e => e.Contains(expected)), "a header with '" + to + "' gives an error naming " + expected + ": " + string.Join("; ", errors));
        }

        [Test] public void CatchesAChangedParameterType() { Catches("swk_world_step(swk_world* world, float dt)", "swk_world_step(swk_world* world, double dt)", "swk_world_step"); }
        [Test] public void CatchesAnExtraParameter() { Catches("swk_noop(int32_t value)", "swk_noop(int32_t value, float extra)", "swk_noop"); }
        [Test] public void CatchesAMissingFunction() { Catches("SWK_EXPORT swk_status swk_noop(int32_t value);", "", "swk_noop"); }
        [Test] public void CatchesAReorderedField() { Catches("float x, y, heading;", "float y, x, heading;", "swk_pose2"); }
        [Test] public void CatchesAWiderField() { Catches("uint32_t tick;", "uint64_t tick;", "swk_event"); }
        [Test] public void CatchesAChangedEnumValue() { Catches("SWK_CAPACITY = 7", "SWK_CAPACITY = 9", "SWK_CAPACITY"); }
        [Test] public void CatchesAChangedConstant() { Catches("#define SWK_API_VERSION 2", "#define SWK_API_VERSION 3", "SWK_API_VERSION"); }
        [Test] public void CatchesAChangedFloatLimit() { Catches("#define SWK_MAX_LOOKAHEAD 10.0f", "#define SWK_MAX_LOOKAHEAD 12.0f", "SWK_MAX_LOOKAHEAD"); }
        [Test] public void CatchesAChangedUnsignedLimit() { Catches("#define SWK_MAX_OBSTACLES 4096u", "#define SWK_MAX_OBSTACLES 4097u", "SWK_MAX_OBSTACLES"); }
        [Test] public void CatchesANewConstant() { Catches("#define SWK_MAX_LOOKAHEAD 10.0f", "#define SWK_MAX_LOOKAHEAD 10.0f\n#define SWK_MAX_THINGS 3", "SWK_MAX_THINGS"); }
        [Test] public void CatchesAChangedBodySteeringField() { Catches("float turn_limit;", "double turn_limit;", "swk_body_steering"); }
    }
}
