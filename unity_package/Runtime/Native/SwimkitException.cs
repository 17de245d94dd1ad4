// A failed runtime call as an exception: the swk_status and the runtime's own message
// (swk_last_error_message), read on the calling thread right after the call.
using System;

namespace Swimkit.Native
{
    public class SwimkitException : Exception
    {
        public SwkStatus Status { get; private set; }
        /// <summary>The message the runtime gave, without the call's name in front.</summary>
        public string RuntimeMessage { get; private set; }

        public SwimkitException(SwkStatus status, string call, string runtimeMessage)
            : base(call + ": " + StatusName(status) + ": " + runtimeMessage)
        {
            Status = status;
            RuntimeMessage = runtimeMessage;
        }

        static string StatusName(SwkStatus status)
        {
            return Enum.IsDefined(typeof(SwkStatus), status) ? status.ToString() : "status " + (int)status;
        }
    }
}
